/* ekf_float.c - see ekf_float.h.  Benchmark-only code: floating point is allowed here. */
#include "ekf_float.h"

#include <math.h>

#define TWO_PI_F 6.28318530718f
#define PI_F 3.14159265359f

static float wrap_pi(float a)
{
    while (a >= PI_F) {
        a -= TWO_PI_F;
    }
    while (a < -PI_F) {
        a += TWO_PI_F;
    }
    return a;
}

static float norm_2pi(float a)
{
    while (a >= TWO_PI_F) {
        a -= TWO_PI_F;
    }
    while (a < 0.0f) {
        a += TWO_PI_F;
    }
    return a;
}

void ekf_f_predict(ekf_f_t *f, float dx, float dy, float dth)
{
    float s = sinf(f->th), c = cosf(f->th);
    float a13 = -dx * c - dy * s, a23 = -dx * s + dy * c;
    f->x += -dx * s + dy * c;
    f->y += dx * c + dy * s;
    f->th = norm_2pi(f->th + dth);
    /* A P A^T, the entries cov_propagate computes */
    {
        float t00 = f->xx + a13 * f->xt, t01 = f->xy + a13 * f->yt, t02 = f->xt + a13 * f->tt;
        float t11 = f->yy + a23 * f->yt, t12 = f->yt + a23 * f->tt;
        f->xx = t00 + t02 * a13;
        f->xy = t01 + t02 * a23;
        f->xt = t02;
        f->yy = t11 + t12 * a23;
        f->yt = t12;
    }
}

int ekf_f_correct(ekf_f_t *f, int axis, float z, float r)
{
    float col[3], k[3], nu, s;
    float *st[3];
    st[0] = &f->x;
    st[1] = &f->y;
    st[2] = &f->th;
    col[0] = axis == 0 ? f->xx : (axis == 1 ? f->xy : f->xt);
    col[1] = axis == 0 ? f->xy : (axis == 1 ? f->yy : f->yt);
    col[2] = axis == 0 ? f->xt : (axis == 1 ? f->yt : f->tt);
    nu = axis == 2 ? wrap_pi(z - f->th) : z - *st[axis];
    s = col[axis] + r;
    if (nu * nu > 25.0f * s) {
        return 1;
    }
    k[0] = col[0] / s;
    k[1] = col[1] / s;
    k[2] = col[2] / s;
    f->x += k[0] * nu;
    f->y += k[1] * nu;
    f->th = norm_2pi(f->th + k[2] * nu);
    f->xx -= k[0] * col[0];
    f->xy -= k[0] * col[1];
    f->xt -= k[0] * col[2];
    f->yy -= k[1] * col[1];
    f->yt -= k[1] * col[2];
    f->tt -= k[2] * col[2];
    return 0;
}

void ekf_f_correct_pose(ekf_f_t *f, const float z[3], const float r[3])
{
    (void)ekf_f_correct(f, 0, z[0], r[0]);
    (void)ekf_f_correct(f, 1, z[1], r[1]);
    (void)ekf_f_correct(f, 2, z[2], r[2]);
}

float f_sin(float a)
{
    return sinf(a);
}

float f_div(float a, float b)
{
    return a / b;
}

float f_add(float a, float b)
{
    return a + b;
}
