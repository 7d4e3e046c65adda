/* Reading a fuzzer's bytes as structured input, shared by the harnesses.
 *
 * A harness reads its discrete choices first (fuzz_byte: mode, law, tick
 * count ...) and then every real field as a pair of bytes (op, mag) applied to
 * a nominal value v, so that the all-zero input is the nominal case and every
 * single mutation is one meaningful change of one field:
 *     op % 8 = 0, 6, 7  v                          (the nominal value)
 *     op % 8 = 1        v * 2^((mag - 128) / 8)    (scaled, 2^-16 .. 2^16)
 *     op % 8 = 2       -v * 2^((mag - 128) / 8)    (sign flipped)
 *     op % 8 = 3        (mag - 128) / 16           (small absolute value)
 *     op % 8 = 4        8 raw bytes as a double    (anything, incl. NaN payloads, denormals)
 *     op % 8 = 5        special[mag % 8]: 0, -0, NaN, +inf, -inf, DBL_MAX, a denormal, 1e-300
 * Past the end of the input every read gives the nominal value (bytes 0). */
#ifndef OSAMPC_FUZZ_INPUT_H
#define OSAMPC_FUZZ_INPUT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const uint8_t *data;
    size_t size, pos;
} fuzz_input;

static unsigned fuzz_byte(fuzz_input *in) { return in->pos < in->size ? in->data[in->pos++] : 0u; }

static double fuzz_real(fuzz_input *in, double nominal)
{
    static const double special[8] = { 0.0,       -0.0,    NAN,      INFINITY,
                                       -INFINITY, DBL_MAX, 4.9e-324, 1e-300 };
    unsigned op = fuzz_byte(in) % 8u, mag = fuzz_byte(in);
    switch (op) {
        case 1:
            return nominal * exp2(((double)mag - 128.0) / 8.0);
        case 2:
            return -nominal * exp2(((double)mag - 128.0) / 8.0);
        case 3:
            return ((double)mag - 128.0) / 16.0;
        case 4: {
            uint8_t raw[8] = { (uint8_t)mag };
            double v;
            int k;
            for (k = 1; k < 8; k++) raw[k] = (uint8_t)fuzz_byte(in);
            memcpy(&v, raw, sizeof v);
            return v;
        }
        case 5:
            return special[mag % 8u];
        default:
            return nominal;
    }
}

/* A reset's pose: position (3) then yaw, each around 0. */
static inline void fuzz_read_pose(fuzz_input *in, double pos[3], double *yaw)
{
    int k;
    for (k = 0; k < 3; k++) pos[k] = fuzz_real(in, 0.0);
    *yaw = fuzz_real(in, 0.0);
}

/* One line of a dumped case: "name = v0 v1 ..." with every bit of each value. */
static inline void fuzz_print_reals(const char *name, const double *v, int n)
{
    int i;
    fprintf(stderr, "%s =", name);
    for (i = 0; i < n; i++) fprintf(stderr, " %.17g", v[i]);
    fprintf(stderr, "\n");
}

/* A harness may set this to print the case (the problem it built) when a
 * contract is violated. */
static void (*fuzz_dump)(void);

/* A violated contract: print what and where, then abort so that libFuzzer
 * reports the input as a crash and keeps it. */
#define FUZZ_ASSERT(cond, ...)                                                                     \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: contract violated: %s: ", __FILE__, __LINE__, #cond);          \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            if (fuzz_dump) fuzz_dump();                                                            \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

#endif
