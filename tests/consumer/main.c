/* A consumer of the installed osampc C library: one OSA tick and one PID
 * baseline tick from a hover at 1 m with the paper's parameters. Checks that
 * the header's real type is the one of the build (EXPECT_REAL_float or
 * EXPECT_REAL_double, given by the build of this program), and that each
 * command is finite and inside the box [U_min, U_max]. Exit code 0 = pass. */
#include <math.h>
#include <stdio.h>
#include "osampc/osa.h"
#include "osampc/pid.h"

static int check_command(const char *who, const osa_real U[4], const osa_real lo[4],
                         const osa_real hi[4])
{
    int k, ok = 1;
    printf("consumer: %s U =", who);
    for (k = 0; k < 4; k++) {
        printf(" %.6g", (double)U[k]);
        ok = ok && isfinite(U[k]) && U[k] >= lo[k] && U[k] <= hi[k];
    }
    printf(" %s\n", ok ? "(finite, in the box)" : "NOT finite and in the box");
    return ok;
}

int main(void)
{
#if defined(EXPECT_REAL_float)
    const unsigned expected_size = sizeof(float);
#elif defined(EXPECT_REAL_double)
    const unsigned expected_size = sizeof(double);
#else
#error "build with EXPECT_REAL_float or EXPECT_REAL_double"
#endif
    static const osa_real start[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) };
    osa_params p;
    osa_controller c;
    osa_pid_params pp;
    osa_pid_controller pid;
    osa_measurement m = {
        { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) }, { 0 }, { 0 }, { 0 }, { 0 }, { 0 }
    };
    osa_setpoint sp = { { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) }, OSA_R(0.0) };
    osa_output out;
    unsigned status, bad = OSA_STATUS_NONFINITE_INPUT | OSA_STATUS_NUMERIC | OSA_STATUS_BAD_PARAMS;
    int ok;

    printf("consumer: osa_real is %s\n", sizeof(osa_real) == sizeof(float) ? "float" : "double");
    if (sizeof(osa_real) != expected_size) {
        printf("consumer: FAILED, osa_real does not match the installed build\n");
        return 1;
    }
    osa_params_default(&p);
    osa_init(&c, &p);
    osa_reset(&c, start, OSA_R(0.0));
    status = osa_update(&c, &m, &sp, OSA_R(0.01), &out);
    ok = check_command("osa_update", out.U, p.U_min, p.U_max) && (status & bad) == 0;

    osa_pid_params_default(&pp);
    osa_pid_init(&pid, &pp);
    osa_pid_reset(&pid, start, OSA_R(0.0));
    status = osa_pid_update(&pid, &m, &sp, OSA_R(0.01), &out);
    ok = check_command("osa_pid_update", out.U, pp.U_min, pp.U_max) && (status & bad) == 0 && ok;

    printf("consumer: %s\n", ok ? "OK" : "FAILED");
    return ok ? 0 : 1;
}
