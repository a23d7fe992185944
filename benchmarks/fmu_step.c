/*
 * The Aerodynamics FMU's step as a plain C host sees it (benchmarks/standalone.py builds and runs
 * this): dlopen the binary, instantiate and initialize (timed), then STEPS steps of one of the
 * reference cases of benchmarks/unsteady.py, each fmi2DoStep timed on its own.
 *   fmu_step BINARY RESOURCE_URI GUID trimmed STEPS VRS U W THETA DELTA
 *   fmu_step BINARY RESOURCE_URI GUID busy STEPS VRS
 * VRS: the value references of airfoil,n_panels,rho,u,w,q,theta,delta (read from the
 * modelDescription by the benchmark), comma-separated;
 * trimmed: NACA 4415, 100 panels, rho 1, the inputs held (E1's trim), dt 0.01 s;
 * busy: NACA 4415, 100 panels, V 30 m/s, dt 0.002 s, a 2 deg pitch oscillation at k = 0.2.
 * Prints "load_s T", "instantiate_s T" (fmi2Instantiate to fmi2ExitInitializationMode) and
 * "steps_s t1 t2 ..." (%.9g), or exits 1 naming the call that failed.
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

static void *lib;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env; (void)category;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s %d] ", name, (int)status);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static void *sym(const char *name)
{
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "no symbol %s\n", name); exit(2); }
    return p;
}

#define CHECK(expr) do { if ((expr) > fmi2Warning) { fprintf(stderr, "%s failed\n", #expr); exit(1); } } while (0)

int main(int argc, char **argv)
{
    if (argc < 7) {
        fprintf(stderr, "usage: %s BINARY URI GUID trimmed|busy STEPS VRS [U W THETA DELTA]\n", argv[0]);
        return 2;
    }
    const int trimmed = !strcmp(argv[4], "trimmed"), steps = atoi(argv[5]);
    if (trimmed && argc < 11) { fprintf(stderr, "trimmed needs U W THETA DELTA\n"); return 2; }
    fmi2ValueReference vr[8];  /* airfoil, n_panels, rho, u, w, q, theta, delta */
    char *p = argv[6];
    for (int i = 0; i < 8; i++, p++)
        vr[i] = (fmi2ValueReference)strtoul(p, &p, 10);
    double t0 = now();
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    printf("load_s %.9g\n", now() - t0);

    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)sym("fmi2SetReal");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)sym("fmi2DoStep");
    const double speed = 30.0, dt = trimmed ? 0.01 : 0.002, omega = 2 * speed * 0.2, amp = 2.0 * (3.14159265358979323846 / 180.0);
    double in[5] = {0, 0, 0, 0, 0};
    const fmi2ValueReference *vin = vr + 3;
    if (trimmed)
        for (int i = 0; i < 4; i++)
            in[i == 2 ? 3 : i == 3 ? 4 : i] = strtod(argv[7 + i], NULL);  /* u w theta delta */
    else
        in[0] = speed;

    t0 = now();
    fmi2Component c = ((fmi2InstantiateTYPE *)sym("fmi2Instantiate"))("aero", fmi2CoSimulation, argv[3], argv[2],
                                                                       &cb, fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
    CHECK(((fmi2SetupExperimentTYPE *)sym("fmi2SetupExperiment"))(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(((fmi2EnterInitializationModeTYPE *)sym("fmi2EnterInitializationMode"))(c));
    const fmi2ValueReference vs = vr[0], vn = vr[1], vrho = vr[2];
    const fmi2String naca = "NACA4415";
    const fmi2Integer panels = 100;
    const fmi2Real rho = 1.0;
    CHECK(((fmi2SetStringTYPE *)sym("fmi2SetString"))(c, &vs, 1, &naca));
    CHECK(((fmi2SetIntegerTYPE *)sym("fmi2SetInteger"))(c, &vn, 1, &panels));
    if (trimmed)
        CHECK(set_real(c, &vrho, 1, &rho));
    CHECK(set_real(c, vin, 5, in));
    CHECK(((fmi2ExitInitializationModeTYPE *)sym("fmi2ExitInitializationMode"))(c));
    printf("instantiate_s %.9g\n", now() - t0);

    printf("steps_s");
    for (int i = 1; i <= steps; i++) {
        if (!trimmed) {
            const double t = i * dt, th = amp * sin(omega * t);
            in[0] = speed * cos(th), in[1] = speed * sin(th), in[2] = amp * omega * cos(omega * t), in[3] = th;
            CHECK(set_real(c, vin, 4, in));
        }
        t0 = now();
        CHECK(do_step(c, (i - 1) * dt, dt, fmi2True));
        printf(" %.9g", now() - t0);
    }
    printf("\n");
    CHECK(((fmi2TerminateTYPE *)sym("fmi2Terminate"))(c));
    ((fmi2FreeInstanceTYPE *)sym("fmi2FreeInstance"))(c);
    return 0;
}
