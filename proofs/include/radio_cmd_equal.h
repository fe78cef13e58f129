/* radio_cmd_equal.h - field-by-field equality of two radio commands, for the radio proof
 * harnesses (iq_ranges/radio_stream, radio_parse_fields, negative/radio_parse_clamp), and the
 * check the last two share; included by relative path, since LP32 builds put the C28x's
 * stdint.h, not this folder, on the path. */
#ifndef IQP_RADIO_CMD_EQUAL_H
#define IQP_RADIO_CMD_EQUAL_H

#include "radio.h"

static int radio_cmd_equal(const radio_cmd_t *a, const radio_cmd_t *b)
{
    return a->cmd == b->cmd && a->avoid == b->avoid && a->use_compass == b->use_compass &&
           a->use_accel == b->use_accel && a->use_global_vision == b->use_global_vision &&
           a->use_local_vision == b->use_local_vision && a->left_mm_s == b->left_mm_s &&
           a->right_mm_s == b->right_mm_s && a->x_mm == b->x_mm && a->y_mm == b->y_mm &&
           a->theta_decideg == b->theta_decideg && a->number == b->number;
}

/* For any packet: 1 unless radio_parse accepts it with a command other than
 * radio_decode_fields' command of the same packet (iq_ranges/radio_parse_fields and its
 * seeded fault negative/radio_parse_clamp assert it). */
static int radio_parse_is_decode_fields(void)
{
    uint_least8_t packet[RADIO_PACKET_BYTES]; /* any packet */
    radio_packet_t pk;
    radio_cmd_t got, want;
    unsigned i;
    for (i = 0; i < RADIO_PACKET_BYTES; i++) {
        pk.b[i] = packet[i];
    }
    if (radio_parse(packet, &got) != RADIO_OK) {
        return 1;
    }
    radio_decode_fields(pk, RADIO_OCTET(packet[0]), &want);
    return radio_cmd_equal(&got, &want);
}

#endif
