# One raw sample of the R3RT's sensors (dissertation section 7.1.1), as sent by the MCU.
std_msgs/Header header          # stamp: time of sampling; frame_id: "r3rt_base"
uint32 sequence                 # MCU frame counter, wraps at 2^32; gaps mean lost frames
uint16[3] encoder_counts        # [counts, 0..1023] MA3 10-bit absolute encoders: roll axis, segment 1 spool, segment 2 spool
float64[3] speed_voltages       # [V] ESCON 50/5 analog speed outputs of the roll, segment 1 and segment 2 motors
