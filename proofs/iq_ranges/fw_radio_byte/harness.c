/* One radio byte of the tick (fw_radio_byte), the modules it calls replaced by their proven
 * contracts. */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    uint8_t raw;
    fw_gv_fix_t *gv;
    uint8_t *which;
    (void)fw_radio_byte(fw, raw, gv, which);
}
