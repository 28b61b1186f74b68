cmake_minimum_required(VERSION 3.8)
project(tslip_vp_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/State.msg"
  "msg/ContactEvent.msg"
  "msg/HipTorqueCommand.msg"
  "msg/TouchdownCommand.msg"
  "msg/StepSummary.msg"
  "msg/EpisodeStatus.msg"
  "msg/CommandRefusal.msg"
  "msg/RecorderProgress.msg"
  DEPENDENCIES std_msgs builtin_interfaces
)

# Workaround for the ROS 2 Jazzy PyPI wheels: their exported
# <pkg>__rosidl_generator_py targets carry the wheel build host's include
# directories (/opt/python/cp311-cp311/include/python3.11 and
# .../site-packages/numpy/_core/include). CMake rejects non-existent include
# directories on imported targets at generate time, so replace them with this
# machine's Python and NumPy include directories (found by rosidl_generator_py
# through find_package(Python3 ... Development NumPy)).
if(NOT Python3_INCLUDE_DIRS OR NOT Python3_NumPy_INCLUDE_DIRS)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
endif()
get_property(_tslip_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_tgt IN LISTS _tslip_imported)
  get_target_property(_incs ${_tgt} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _incs)
    continue()
  endif()
  set(_fixed "")
  set(_changed FALSE)
  foreach(_dir IN LISTS _incs)
    if(_dir MATCHES "^/opt/python/")
      set(_changed TRUE)
      if(_dir MATCHES "numpy")
        list(APPEND _fixed ${Python3_NumPy_INCLUDE_DIRS})
      else()
        list(APPEND _fixed ${Python3_INCLUDE_DIRS})
      endif()
    else()
      list(APPEND _fixed "${_dir}")
    endif()
  endforeach()
  if(_changed)
    list(REMOVE_DUPLICATES _fixed)
    set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
