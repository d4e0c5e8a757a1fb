"""What every shell (ROS now, NAOqi later) shares around the core: the supervised tick, the health
bookkeeping and the validation of converted inputs. Plain Python, no ROS, driven by explicit time."""
