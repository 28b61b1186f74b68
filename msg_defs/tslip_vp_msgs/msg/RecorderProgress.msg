# Progress of a run's recorder (CONTRACT.md, "Flow control"). The plant of run `run_id`, told to
# expect a recorder, does not run more than transport.recorder_window ticks ahead of `tick`.
# Published on `recorder_progress` by the recorder (RELIABLE, VOLATILE, KEEP_LAST 1) after it
# wrote messages, and at least every 0.1 s while it runs.

std_msgs/Header header      # stamp = the recorder's wall clock
uint64 run_id               # the run it records
uint64 tick                 # highest State.tick written to the bag
uint64 messages             # messages written so far
uint64 messages_flushed     # of those, flushed to disk (what a crash of the recorder keeps)
bool final                  # the recorder has closed the bag
