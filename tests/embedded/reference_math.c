/* Correctly rounded float elementary functions for the strict replay: the
 * double function rounded once to float. glibc (host) and newlib (M4F)
 * implement sinf, cosf and asinf differently, each within about 1 ulp, and
 * the core amplifies such a difference (e_phi = phi - phi_ref cancels), so
 * the strict 4-ulp comparison links these same definitions into the host
 * recorder and the M4F binary; they then differ only where the compiler and
 * the FPU do. Both doubles are within 1 double ulp of the true value, so the
 * float results agree unless it lies within ~2^-28 ulp of a rounding midpoint.
 * The core calls nothing else that rounds (sqrtf is exact on both; fmodf and
 * fabsf are exact). sincosf: GCC on glibc fuses sinf/cosf of one argument. */
#include <math.h>

float sinf(float x);
float cosf(float x);
float asinf(float x);
void sincosf(float x, float *s, float *c);

float sinf(float x) { return (float)sin((double)x); }
float cosf(float x) { return (float)cos((double)x); }
float asinf(float x) { return (float)asin((double)x); }
void sincosf(float x, float *s, float *c)
{
    *s = sinf(x);
    *c = cosf(x);
}
