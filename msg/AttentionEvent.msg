# Published on /overtAttention/events: one thing the attention node decided or noticed, and why.
# The union of what Pepper's ALBasicAwareness and ALTracker and iCub's gaze controller report.
# header.stamp: when it happened (the tick's time); header.frame_id: the frame of `direction`.

string MODE_CHANGED=mode_changed
string TARGET_CHANGED=target_changed
string SHIFT_STARTED=shift_started
string SHIFT_DONE=shift_done
string TARGET_LOST=target_lost
string BASE_TURN_STARTED=base_turn_started
string BASE_TURN_DONE=base_turn_done
string SEEKING_RESULT=seeking_result
string INPUT_STALE=input_stale
string INPUT_BACK=input_back

Header header
# One of the constants above.
string kind
# The attention mode when it happened (the wire string of the set_mode service).
string mode
# The target: a face label, "voice", a location, a scan place; empty when there is none.
string target_id
# Unit vector toward the target in header.frame_id (all zero when there is no direction).
geometry_msgs/Vector3 direction
# The target's score (saliency, or the social score); NaN when it has none.
float64 score
# The best candidate that lost, and its score (empty and NaN when there was none).
string runner_up_id
float64 runner_up_score
# A short explanation, for a person reading `rostopic echo`.
string reason
