/* placeholder: replaced by the real implementation */
#include "IQmathLib.h"
int32_t iq_div(int32_t a, int32_t b, int q) { (void)q; return b ? a / b : 0; }
int32_t iq_sqrt(int32_t a, int q) { (void)q; return a; }
int32_t iq_mag(int32_t a, int32_t b) { return a + b; }
int32_t iq_sin_q(int32_t a, int qi, int qo) { (void)qi; (void)qo; return a; }
int32_t iq_cos_q(int32_t a, int qi, int qo) { (void)qi; (void)qo; return a; }
void iq_sincos_q(int32_t a, int qi, int qo, int32_t *s, int32_t *c) { *s = iq_sin_q(a, qi, qo); *c = iq_cos_q(a, qi, qo); }
int32_t iq_sin_pu(int32_t a, int q) { (void)q; return a; }
int32_t iq_cos_pu(int32_t a, int q) { (void)q; return a; }
int32_t iq_atan2(int32_t y, int32_t x, int q) { (void)q; return y + x; }
int32_t iq_atan2_pu(int32_t y, int32_t x, int q) { (void)q; return y + x; }
