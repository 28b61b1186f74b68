# Gaits the paper's cases start from (tslip_vp.gait.library; ./tslip-vp gaits rewrites it).
# Level: duty factor on the paper's level line, damper dissipating 10 % of the spring energy.
# Downhill (VP_B): the level gait's mean trunk pitch, duty factor as close below the target
# as a periodic gait with stance ending by 98 % of the step allows.
vp_b_2.0:
  open_loop_eigenvalues:
  - 1.2547363433597012
  - 1.2249030449681555
  - 1.2249030449681555
  - 1.0049826212126234
  vp_type: vp_b
  speed: 2.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0843288335062298
    x_dot: 2.0
    theta: 1.3805320679772324
    theta_dot: 0.3607400885121817
  theta_td: 1.3237996228621753
  r_vp: -0.3
  theta_vp: 0.0
  c: 1291.729054365656
  duty_factor: 0.3499998734605339
  mean_theta_step: 1.3813435360728565
  mean_theta_stance: 1.3810457072635034
  peak_grf_y_bw: 2.335787885794289
  residual: 2.3824229544500142e-05
  conditions:
    duty_factor: 0.35
    damping_fraction: 0.1
vp_b_2.0_dh10:
  open_loop_eigenvalues:
  - 1.29904278894753
  - 1.29904278894753
  - 1.0015719257162967
  - 0.10391423997790128
  vp_type: vp_b
  speed: 2.0
  drop: -0.1
  initial:
    x: 0.0
    y: 1.059321033195183
    x_dot: 2.0
    theta: 1.3668583113717825
    theta_dot: 0.3561580499938749
  theta_td: 1.3721357131102534
  r_vp: -0.3
  theta_vp: 0.0
  c: 9429.879236822293
  duty_factor: 0.3200001944149414
  mean_theta_step: 1.3813435584485205
  mean_theta_stance: 1.3781724748697395
  peak_grf_y_bw: 3.0752222407639622
  residual: 3.204922185706671e-05
  conditions:
    duty_factor: 0.3200000000000009
    theta_mean: 1.3813435360728565
vp_b_2.0_dh20:
  open_loop_eigenvalues:
  - 1.302484147078378
  - 1.302484147078378
  - 0.9987931815785361
  - 0.023781443299277366
  vp_type: vp_b
  speed: 2.0
  drop: -0.2
  initial:
    x: 0.0
    y: 1.0512399072379248
    x_dot: 2.0
    theta: 1.3584891064355704
    theta_dot: 0.34523070276926926
  theta_td: 1.3937721073929656
  r_vp: -0.3
  theta_vp: 0.0
  c: 11786.1618118663
  duty_factor: 0.2849996490570597
  mean_theta_step: 1.3813435092167885
  mean_theta_stance: 1.375678031278691
  peak_grf_y_bw: 4.016169249663279
  residual: 4.018139302330859e-05
  conditions:
    duty_factor: 0.2850000000000009
    theta_mean: 1.3813435360728565
vp_b_2.0_dh30:
  open_loop_eigenvalues:
  - 1.32309460656857
  - 1.32309460656857
  - 0.999501727798113
  - 0.009653042631552006
  vp_type: vp_b
  speed: 2.0
  drop: -0.3
  initial:
    x: 0.0
    y: 1.0494818950358393
    x_dot: 2.0
    theta: 1.3534145638460109
    theta_dot: 0.33102477956952403
  theta_td: 1.405522947556032
  r_vp: -0.3
  theta_vp: 0.0
  c: 12011.186055928458
  duty_factor: 0.2549991896128706
  mean_theta_step: 1.3813435148725663
  mean_theta_stance: 1.373628622444081
  peak_grf_y_bw: 4.853057305604836
  residual: 5.1383048679465304e-05
  conditions:
    duty_factor: 0.2550000000000007
    theta_mean: 1.3813435360728565
vp_b_2.0_dh40:
  open_loop_eigenvalues:
  - 1.3403239281863215
  - 1.3403239281863215
  - 0.9999213169913981
  - 0.0027281061436503864
  vp_type: vp_b
  speed: 2.0
  drop: -0.39999999999999997
  initial:
    x: 0.0
    y: 1.048034975699274
    x_dot: 2.0
    theta: 1.3494301765774406
    theta_dot: 0.3196792920293691
  theta_td: 1.4136836918895652
  r_vp: -0.3
  theta_vp: 0.0
  c: 12081.811043598089
  duty_factor: 0.23499423405835226
  mean_theta_step: 1.3811566880336166
  mean_theta_stance: 1.3714674499730362
  peak_grf_y_bw: 5.597865412652511
  residual: 0.0008748624534460347
  conditions:
    duty_factor: 0.23500000000000032
    theta_mean: 1.3813435360728565
vp_b_3.0:
  open_loop_eigenvalues:
  - 1.1782537740222827
  - 1.1782537740222827
  - 1.0327937342441609
  - 0.9201219636660878
  vp_type: vp_b
  speed: 3.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0715681215713455
    x_dot: 3.0
    theta: 1.4182958707084612
    theta_dot: 0.4001490375651565
  theta_td: 1.2627956745347133
  r_vp: -0.3
  theta_vp: 0.0
  c: 999.7121828191758
  duty_factor: 0.3166673613793067
  mean_theta_step: 1.418962132592951
  mean_theta_stance: 1.4186863802192804
  peak_grf_y_bw: 2.5316451173611036
  residual: 4.229969466562622e-05
  conditions:
    duty_factor: 0.31666666666666665
    damping_fraction: 0.1
vp_b_3.0_dh10:
  open_loop_eigenvalues:
  - 1.1870488378753494
  - 1.1870488378753494
  - 0.9993698835750157
  - 0.062235266661212346
  vp_type: vp_b
  speed: 3.0
  drop: -0.1
  initial:
    x: 0.0
    y: 1.0377253772859854
    x_dot: 3.0
    theta: 1.403893917014933
    theta_dot: 0.38310273738236855
  theta_td: 1.3142325880875108
  r_vp: -0.3
  theta_vp: 0.0
  c: 7558.375594477264
  duty_factor: 0.30083321779659994
  mean_theta_step: 1.4189621229812854
  mean_theta_stance: 1.4160902312717585
  peak_grf_y_bw: 3.0869684293654163
  residual: 4.195528163908335e-05
  conditions:
    duty_factor: 0.3008333333333346
    theta_mean: 1.418962132592951
vp_b_3.0_dh20:
  open_loop_eigenvalues:
  - 1.198084835771466
  - 1.198084835771466
  - 0.99953193388134
  - 0.0022337381399842393
  vp_type: vp_b
  speed: 3.0
  drop: -0.2
  initial:
    x: 0.0
    y: 1.025176976756308
    x_dot: 3.0
    theta: 1.3953506602480108
    theta_dot: 0.36472218028348696
  theta_td: 1.338783384293289
  r_vp: -0.3
  theta_vp: 0.0
  c: 9530.710173079235
  duty_factor: 0.2649997058600421
  mean_theta_step: 1.4189621171794682
  mean_theta_stance: 1.4135696859998628
  peak_grf_y_bw: 3.9647579382345937
  residual: 5.406107600558485e-05
  conditions:
    duty_factor: 0.2650000000000003
    theta_mean: 1.418962132592951
vp_b_3.0_dh30:
  open_loop_eigenvalues:
  - 1.2233415080168026
  - 1.2233415080168026
  - 1.0014604143822998
  - 0.005617412705879463
  vp_type: vp_b
  speed: 3.0
  drop: -0.3
  initial:
    x: 0.0
    y: 1.0208203036578694
    x_dot: 3.0
    theta: 1.3898950355366695
    theta_dot: 0.35344236542192486
  theta_td: 1.3507099012803754
  r_vp: -0.3
  theta_vp: 0.0
  c: 9617.529590907187
  duty_factor: 0.23497134444132312
  mean_theta_step: 1.418893986311905
  mean_theta_stance: 1.4110553709652478
  peak_grf_y_bw: 4.7610695290306735
  residual: 0.0005762493982253147
  conditions:
    duty_factor: 0.2350000000000007
    theta_mean: 1.418962132592951
vp_b_3.0_dh40:
  open_loop_eigenvalues:
  - 1.215296142878696
  - 1.215296142878696
  - 0.9992605138714152
  - 0.008735856400310826
  vp_type: vp_b
  speed: 3.0
  drop: -0.39999999999999997
  initial:
    x: 0.0
    y: 1.017018056448067
    x_dot: 3.0
    theta: 1.392498238203246
    theta_dot: 0.2699500856648283
  theta_td: 1.3580972431058167
  r_vp: -0.25
  theta_vp: 0.0
  c: 9616.555410409488
  duty_factor: 0.2149708060486019
  mean_theta_step: 1.4189621125153347
  mean_theta_stance: 1.4113362580926994
  peak_grf_y_bw: 5.47319831479976
  residual: 4.663614637934188e-05
  conditions:
    duty_factor: 0.21497134444141447
    theta_mean: 1.4189621323799648
vp_b_4.0:
  open_loop_eigenvalues:
  - 1.1136639100170787
  - 1.1136639100170787
  - 1.0053751127944057
  - 0.6132076550896061
  vp_type: vp_b
  speed: 4.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0613320441763685
    x_dot: 4.0
    theta: 1.429532414320896
    theta_dot: 0.41106510924356493
  theta_td: 1.2153112127226062
  r_vp: -0.3
  theta_vp: 0.0
  c: 775.5211743629246
  duty_factor: 0.2833344394714962
  mean_theta_step: 1.4300935081832826
  mean_theta_stance: 1.429826143311342
  peak_grf_y_bw: 2.809349952131014
  residual: 5.739575553320719e-05
  conditions:
    duty_factor: 0.2833333333333333
    damping_fraction: 0.1
vp_b_4.0_dh10:
  open_loop_eigenvalues:
  - 1.1233989896470074
  - 1.1233989896470074
  - 0.9998936639312788
  - 0.02600771696349266
  vp_type: vp_b
  speed: 4.0
  drop: -0.1
  initial:
    x: 0.0
    y: 1.0254520432601895
    x_dot: 4.0
    theta: 1.4153847773742159
    theta_dot: 0.3954288180506455
  theta_td: 1.2611453214878348
  r_vp: -0.3
  theta_vp: 0.0
  c: 5007.499225003593
  duty_factor: 0.2691666108003322
  mean_theta_step: 1.4300935051354176
  mean_theta_stance: 1.4274969844159369
  peak_grf_y_bw: 3.266400747858312
  residual: 6.548694531804955e-05
  conditions:
    duty_factor: 0.2691666666666665
    theta_mean: 1.4300935081832826
vp_b_4.0_dh20:
  open_loop_eigenvalues:
  - 1.1163041085927716
  - 1.1163041085927716
  - 0.9979546333321436
  - 0.07020839789903505
  vp_type: vp_b
  speed: 4.0
  drop: -0.2
  initial:
    x: 0.0
    y: 1.0015619257263157
    x_dot: 4.0
    theta: 1.4057851877837764
    theta_dot: 0.3621972126471771
  theta_td: 1.294222923398323
  r_vp: -0.3
  theta_vp: 0.0
  c: 7898.5434157759155
  duty_factor: 0.25499701756683457
  mean_theta_step: 1.430093371622604
  mean_theta_stance: 1.4253265850242807
  peak_grf_y_bw: 3.9454910953223443
  residual: 9.560582416456853e-05
  conditions:
    duty_factor: 0.25500000000000184
    theta_mean: 1.4300935081832826
vp_b_4.0_dh30:
  open_loop_eigenvalues:
  - 1.1456198796502866
  - 1.1456198796502866
  - 1.0009188096346473
  - 0.04245597800877095
  vp_type: vp_b
  speed: 4.0
  drop: -0.3
  initial:
    x: 0.0
    y: 0.9942002877061076
    x_dot: 4.0
    theta: 1.3996730578786594
    theta_dot: 0.3620143524054748
  theta_td: 1.3022088499846556
  r_vp: -0.3
  theta_vp: 0.0
  c: 7767.179416690345
  duty_factor: 0.22291349088285237
  mean_theta_step: 1.430070295371276
  mean_theta_stance: 1.4227855068169815
  peak_grf_y_bw: 4.726572454495005
  residual: 0.0004986210632709209
  conditions:
    duty_factor: 0.222916666666666
    theta_mean: 1.4300935081832826
vp_b_4.0_dh40:
  open_loop_eigenvalues:
  - 1.1709914728482924
  - 1.1709914728482924
  - 1.0003050901172397
  - 0.03222723184941814
  vp_type: vp_b
  speed: 4.0
  drop: -0.39999999999999997
  initial:
    x: 0.0
    y: 0.9883874704120915
    x_dot: 4.0
    theta: 1.3941312849648202
    theta_dot: 0.36110847407925883
  theta_td: 1.3093574659407008
  r_vp: -0.3
  theta_vp: 0.0
  c: 7718.669984301212
  duty_factor: 0.2029173435598758
  mean_theta_step: 1.4300935115430384
  mean_theta_stance: 1.420746404489709
  peak_grf_y_bw: 5.398229935770938
  residual: 0.00011962170763313296
  conditions:
    duty_factor: 0.20291666666666713
    theta_mean: 1.4300935081832826
vp_b_5.0:
  open_loop_eigenvalues:
  - 1.0549826396556399
  - 1.0549826396556399
  - 1.007854391503985
  - 0.35829672700202375
  vp_type: vp_b
  speed: 5.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0540377216699421
    x_dot: 5.0
    theta: 1.4298387322060915
    theta_dot: 0.4185252572343212
  theta_td: 1.1732091332433587
  r_vp: -0.3
  theta_vp: 0.0
  c: 608.8975170504683
  duty_factor: 0.25000584227015893
  mean_theta_step: 1.4303408374929705
  mean_theta_stance: 1.430065971579562
  peak_grf_y_bw: 3.1816419623318453
  residual: 9.967821241119168e-05
  conditions:
    duty_factor: 0.25
    damping_fraction: 0.1
vp_b_5.0_dh10:
  open_loop_eigenvalues:
  - 1.0863577050132174
  - 1.0863577050132174
  - 0.999828063535738
  - 0.004276553768974966
  vp_type: vp_b
  speed: 5.0
  drop: -0.1
  initial:
    x: 0.0
    y: 1.0173839755891296
    x_dot: 5.0
    theta: 1.4159844741644283
    theta_dot: 0.41121145090868605
  theta_td: 1.2107261948265373
  r_vp: -0.3
  theta_vp: 0.0
  c: 3217.513443369078
  duty_factor: 0.23749913036769282
  mean_theta_step: 1.4303408115399727
  mean_theta_stance: 1.4279648570191639
  peak_grf_y_bw: 3.574669555759
  residual: 0.00010863223250368037
  conditions:
    duty_factor: 0.23749999999999952
    theta_mean: 1.4303408374929705
vp_b_5.0_dh20:
  open_loop_eigenvalues:
  - 1.0885208672612847
  - 1.0885208672612847
  - 1.0009371973025103
  - 0.08030927443331717
  vp_type: vp_b
  speed: 5.0
  drop: -0.2
  initial:
    x: 0.0
    y: 0.9914829337478882
    x_dot: 5.0
    theta: 1.4055234365311857
    theta_dot: 0.39023528300802046
  theta_td: 1.239057481247643
  r_vp: -0.3
  theta_vp: 0.0
  c: 5050.213594783342
  duty_factor: 0.2250037966177167
  mean_theta_step: 1.4303409340872912
  mean_theta_stance: 1.4258934409819817
  peak_grf_y_bw: 4.136459697888896
  residual: 0.00013197724072178119
  conditions:
    duty_factor: 0.22500000000000006
    theta_mean: 1.4303408374929705
vp_b_5.0_dh30:
  open_loop_eigenvalues:
  - 1.1162356337172792
  - 1.1162356337172792
  - 0.9979078646120436
  - 0.05718811170002652
  vp_type: vp_b
  speed: 5.0
  drop: -0.3
  initial:
    x: 0.0
    y: 0.9796070301809496
    x_dot: 5.0
    theta: 1.3980068456171009
    theta_dot: 0.3909595858277812
  theta_td: 1.2487501543706476
  r_vp: -0.3
  theta_vp: 0.0
  c: 5434.086410295666
  duty_factor: 0.2024920504691018
  mean_theta_step: 1.4303406483425494
  mean_theta_stance: 1.423684090047048
  peak_grf_y_bw: 4.8320962024080485
  residual: 0.00016383863306845825
  conditions:
    duty_factor: 0.2024999999999992
    theta_mean: 1.4303408374929705
vp_b_5.0_dh40:
  open_loop_eigenvalues:
  - 1.1249079367888022
  - 1.1249079367888022
  - 0.9983562842481466
  - 0.057826815511691235
  vp_type: vp_b
  speed: 5.0
  drop: -0.39999999999999997
  initial:
    x: 0.0
    y: 0.966784914725328
    x_dot: 5.0
    theta: 1.3919505704280837
    theta_dot: 0.38042138589426133
  theta_td: 1.2603225634134656
  r_vp: -0.3
  theta_vp: 0.0
  c: 5915.158639904539
  duty_factor: 0.1899943355845091
  mean_theta_step: 1.430340698060533
  mean_theta_stance: 1.4216430814712842
  peak_grf_y_bw: 5.422562163802171
  residual: 0.00017746439094956656
  conditions:
    duty_factor: 0.18999999999999992
    theta_mean: 1.4303408374929705
vp_a_2.0:
  open_loop_eigenvalues:
  - 2.0938090214944696
  - 0.9727015867583642
  - 0.9727015867583642
  - 0.9225042530737969
  vp_type: vp_a
  speed: 2.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0728712222236902
    x_dot: 2.0
    theta: 1.4521275735837975
    theta_dot: -0.2362867589330947
  theta_td: 1.3149625979766872
  r_vp: 0.3
  theta_vp: 0.11984064150921211
  c: 1504.9007434172659
  duty_factor: 0.4000000000000012
  mean_theta_step: 1.4515364900566095
  mean_theta_stance: 1.4516154919162976
  peak_grf_y_bw: 2.0551628957316277
  residual: 1.3322676295501878e-15
  conditions:
    duty_factor: 0.4
    damping_fraction: 0.1
vp_a_3.0:
  open_loop_eigenvalues:
  - 1.2467545537538185
  - 0.975036586842903
  - 0.975036586842903
  - 0.8359924472143017
  vp_type: vp_a
  speed: 3.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0604833619421787
    x_dot: 3.0
    theta: 1.4676987390865877
    theta_dot: -0.2378834876947102
  theta_td: 1.2607800964171754
  r_vp: 0.3
  theta_vp: 0.10408814948311793
  c: 1129.086442520821
  duty_factor: 0.3600000000000003
  mean_theta_step: 1.4672458310065288
  mean_theta_stance: 1.4673035870529212
  peak_grf_y_bw: 2.2164257190477112
  residual: 4.9960036108132044e-15
  conditions:
    duty_factor: 0.36000000000000004
    damping_fraction: 0.1
vp_a_4.0:
  open_loop_eigenvalues:
  - 1.0292134830825415
  - 0.9756908517578214
  - 0.9756908517578214
  - 0.32737318596826787
  vp_type: vp_a
  speed: 4.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0510157399158608
    x_dot: 4.0
    theta: 1.47073311077025
    theta_dot: -0.23049666027784838
  theta_td: 1.2199937377022148
  r_vp: 0.3
  theta_vp: 0.10100195867438214
  c: 857.205658887813
  duty_factor: 0.3199999999999992
  mean_theta_step: 1.4703595172886377
  mean_theta_stance: 1.4704024379774647
  peak_grf_y_bw: 2.4616397075897285
  residual: 5.10702591327572e-15
  conditions:
    duty_factor: 0.32
    damping_fraction: 0.1
vp_a_5.0:
  open_loop_eigenvalues:
  - 1.0106807821919153
  - 0.9833493964879668
  - 0.9833493964879668
  - 0.026192532262148766
  vp_type: vp_a
  speed: 5.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0435059020792476
    x_dot: 5.0
    theta: 1.4688939847835405
    theta_dot: -0.2269026236812108
  theta_td: 1.1828358519986217
  r_vp: 0.3
  theta_vp: 0.102885605739302
  c: 662.8691188206469
  duty_factor: 0.27999999999999997
  mean_theta_step: 1.4685608176881395
  mean_theta_stance: 1.46859149871157
  peak_grf_y_bw: 2.798100423067666
  residual: 4.440892098500626e-15
  conditions:
    duty_factor: 0.28
    damping_fraction: 0.1
