# One radio message of a beaconswarm trial, as the robots received it at one control
# tick (docs/viewer.md, "MCAP and ROS 2"). Every robot broadcasts one message a tick
# (10 Hz); this one is in a recording when at least one robot received it.

# The tick's simulated time; frame_id "map".
std_msgs/Header header

# The sender's robot index, which is also its radio address (0 is the base beacon).
uint32 sender

# The message's bits, bit 0 first (docs/model.md, "Message bits"):
# role 1 (1: beacon, 0: explorer) | redeployment phase 1 | desired direction 2 |
# forwards hop-count 7 (an explorer: its distance to its goal in cm, at most 127) |
# reverse hop-count 7 | room reverse hop-count 6: 24 bits. With a direction of K > 4
# (the scanner beacons), the direction's higher bits are bits 25-27. The launch
# request (bit 24) and the crowd hold (bits 28-29) are not exposed and are 0 here.
uint32 bits

# The robots that received it at this tick (packet loss and line of sight decide).
uint32[] receivers
