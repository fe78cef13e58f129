/* radio_parse passes radio_decode_fields' command on unchanged: for any packet, a command
 * radio_parse accepts is, field by field, radio_decode_fields' command of the same packet.
 * With iq_ranges/radio_fields (radio_decode_fields' fields are RADIO_FIELDS_SPEC) the fields of
 * every accepted command are the packet's bits where the command table of 7.2.5.1 places them.
 * Both functions run as code (no contract replaced): stating RADIO_FIELDS_SPEC in radio_parse's
 * own contract cost its proof and radio_receive's their coverage runs (radio.h). */
#include "radio.h"

#include "../../include/radio_cmd_equal.h"

void harness(void);

void harness(void)
{
    ASSERT(radio_parse_is_decode_fields(), "radio_parse: an accepted command is radio_decode_fields' command");
}
