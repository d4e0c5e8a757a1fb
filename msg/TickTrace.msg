# One tick of the node's control loop, published on /overtAttention/ticks only while someone
# subscribes (overt-attention record): a replay steps the core at the node's own times with the
# inputs the node's snapshot held, so it decides as the node did. Times are seconds of ROS time,
# exactly as the core was given them.
float64 stamp_s                     # the tick's time
uint32 requests                     # set_mode requests accepted before this tick
string request_state                # the last accepted request
geometry_msgs/Point request_location
bool head_released                  # this tick planned from the measured joints (a failed goal retried)
string[] roles                      # the inputs in the tick's snapshot: JointStates, FaceDetection, ...
float64[] arrivals_s                # each one's arrival at the node, the stamp its conversion used
float64[] header_stamps_s           # each one's header stamp (0: the message has none)
uint32[] checksums                  # of a message without a header: CRC-32 of its serialised bytes
