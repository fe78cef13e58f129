/*
 * firmware.h - the firmware's public interface: every module header, in dependency order.
 * The Python binding (tools/iqp/binding.py) is generated from what this header declares.
 */
#ifndef IQP_FIRMWARE_H
#define IQP_FIRMWARE_H

#include "IQmathLib.h"
#include "ranges.h"
#include "fxp.h"
#include "angle.h"
#include "odometry.h"
#include "cov.h"
#include "matrix_gen.h"
#include "ekf.h"
#include "latency.h"
#include "sensors.h"
#include "drive.h"
#include "hal.h"
#include "radio.h"
#include "vfh.h"

#include "behaviour.h"
#include "control.h"
#include "hal_host.h"

#endif /* IQP_FIRMWARE_H */
