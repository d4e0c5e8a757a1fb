# What the CSSR4Africa face detection node publishes on /faceDetection/data (same text, same MD5).
# centroids[i].x, .y: box centre in pixels of the face node's colour image; .z: depth in metres,
# 0.0 when unknown. width, height: box size in pixels. face_label_id: stable tracker identities.
string[] face_label_id
geometry_msgs/Point[] centroids
float32[] width
float32[] height
bool[] mutualGaze
