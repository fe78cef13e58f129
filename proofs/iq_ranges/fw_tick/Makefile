# The whole 1 ms tick, for any raw inputs: the state stays within FW_OK (pose in the field plus margin, heading normalised, P within its invariant) and nothing overflows anywhere. With fw_init this covers every tick by induction.
FUNCTION = fw_tick
USES = fw_sense_radio fw_sense_motion ekf_predict cov_guard_minors lat_push fw_correct fw_plan bhv_step drive_delta_angle drive_ramp
SOURCES = control.c ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c latency.c sensors.c radio.c vfh.c drive.c behaviour.c
UNWIND = 14
OBJECT_BITS = 12
# Line coverage (--cover location) does not finish within COVER_TIMEOUT here (measured on
# 2026-12-12; a second symbolic execution would double the cost): vacuity rests on the
# reachability goals (the harness's end and the REACHED marks of the function under proof).
COVER = goals
# Symbolic execution dominates here (fw_t's arrays, field by field): without array field
# sensitivity it takes 40 % less time (fw_tick LP32: 84 s -> 53 s, 2026-12-17).
CBMC_FLAGS = --no-array-field-sensitivity
# 50-110 s of CPU per data model beside another proof on 2 cores (2026-12-17); the limit
# leaves room for a loaded machine (the 120 s target is tracked by make bench).
TIMEOUT = 240
include ../../Makefile.common
