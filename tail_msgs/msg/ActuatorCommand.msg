# A command to the tail's motor drivers; the meaning and unit of `values` follow `mode`.
uint8 MODE_DISABLED = 0         # drivers disabled, values ignored
uint8 MODE_CABLE_TENSION = 1    # values [N]: USRT cable tensions T_1..T_6 (Eq. 6.39), R3RT (tau [N m], T_1, T_2) (Eq. 6.2)
uint8 MODE_JOINT_TORQUE = 2     # values [N m]: generalized forces on the tail state coordinates
uint8 MODE_MOTOR_CURRENT = 3    # values [A]: ESCON current set points, one per motor
uint8 MODE_MOTOR_VELOCITY = 4   # values [rad/s]: motor shaft speed set points, one per motor

std_msgs/Header header          # stamp: time the command was computed; frame_id: tail base frame
string tail                     # "r3rt" or "usrt"
uint8 mode                      # one of the MODE_* constants above
float64[] values                # see mode
