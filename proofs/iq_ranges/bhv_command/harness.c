/* A validated motion command switches the behaviour within its invariant. */
#include "behaviour.h"

void harness(void);

void harness(void)
{
    bhv_t *b;
    const radio_cmd_t *cmd;
    int32_t x, y, th;
    bhv_command(b, cmd, x, y, th);
}
