/* NEGATIVE: radio_parse clamping an orientation above K_ANGLE_RAW_MAX to it instead of
 * rejecting it (mutation.json); the harness of iq_ranges/radio_parse_fields. */
#include "radio.h"

#include "../../include/radio_cmd_equal.h"

void harness(void);

void harness(void)
{
    ASSERT(radio_parse_is_decode_fields(), "radio_parse: an accepted command is radio_decode_fields' command");
}
