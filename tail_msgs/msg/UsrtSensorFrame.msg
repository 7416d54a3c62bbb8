# One raw sample of the USRT's sensors (dissertation section 7.1.2), as sent by the MCU.
std_msgs/Header header          # stamp: time of sampling; frame_id: "usrt_base"
uint32 sequence                 # MCU frame counter, wraps at 2^32; gaps mean lost frames
float64[12] distances           # [m] displacement-sensor distances, joint j sensors at 2(j-1), 2(j-1)+1 (Eqs. 7.1-7.4)
geometry_msgs/Vector3[7] gyros  # [rad/s] angular rate of links 0..6, each in its own link frame (Eqs. 7.13-7.15)
