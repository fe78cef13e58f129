# The whole 1 ms tick, for any raw inputs: the state stays within FW_OK (pose in the field plus margin, heading normalised, P within its invariant) and nothing overflows anywhere. With fw_init this covers every tick by induction.
FUNCTION = fw_tick
USES = fw_sense_radio odo_update coll_update ekf_predict lat_push sensor_compass ekf_correct_compass sensor_pose lat_compensate ekf_correct_pose vfh_evaluate bhv_goal bhv_step drive_delta_angle drive_ramp iq_mag iq_atan2 angle_to_rad sensor_mm_to_m
SOURCES = control.c ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c latency.c sensors.c radio.c vfh.c drive.c behaviour.c
UNWIND = 10
CBMC_FLAGS = --object-bits 12
include ../../Makefile.common
