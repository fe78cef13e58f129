/* fw_init: the firmware starts within FW_OK. */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    const pose_t *start;
    int32_t vp, vt;
    fw_init(fw, start, vp, vt);
}
