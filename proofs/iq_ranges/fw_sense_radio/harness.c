/* The radio stage of the tick (fw_sense_radio), every module it calls replaced by its proven
 * contract. */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    const fw_inputs_t *in;
    fw_gv_fix_t *gv;
    fw_radio_log_t *log;
    fw_sense_radio(fw, in, gv, log);
}
