/*
 * firmware.h - the firmware's public interface: every module header, in dependency order.
 * The Python binding (tools/iqp/binding.py) is generated from what this header declares.
 */
#ifndef IQP_FIRMWARE_H
#define IQP_FIRMWARE_H

#include "IQmathLib.h"
#include "ranges.h"

#endif /* IQP_FIRMWARE_H */
