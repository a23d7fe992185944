/*
 * A plain C FMI 3.0 co-simulation host for the tests, one FMU: dlopen (LoadLibrary on Windows)
 * only; it builds with gcc for linux64 and with mingw-w64 for win64 (run under Wine by the
 * tests). It reads a plan (argv[1]) of lines
 *   fmu BINARY RESOURCE_PATH TOKEN        the FMU
 *   uint64 VR VALUE                       a structural parameter, set in Configuration Mode
 *   real|int|bool|string VR VALUE         a start value, set in Initialization Mode
 *   ramp VR START SLOPE                   a Float64 input start + slope t, set before every step
 *   record VR COUNT                       a Float64 (COUNT 1) or an array printed at every point
 *   run START STEP STEPS                  instantiate, configure, initialize, step, free
 * It prints "run 1" then one line "t v1 v2 ..." per point (%.17g), and "status S" at the end
 * (the worst FMI status seen); messages the FMU logs go to stderr.
 */
#if defined(_WIN32)
#define __USE_MINGW_ANSI_STDIO 1
#include <fcntl.h>
#include <io.h>
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define MAX_ITEMS 256

typedef struct { char kind[16]; fmi3ValueReference vr; char value[4096]; double slope; size_t count; } Item;

static int worst = 0;

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category ? category : "", message ? message : "");
}

static void check(fmi3Status s, const char *what)
{
    if ((int)s > worst) worst = (int)s;
    if (s > fmi3Warning) fprintf(stderr, "%s returned %d\n", what, (int)s);
}

#define BIND(name) fmi3##name##TYPE *name = (fmi3##name##TYPE *)SYMBOL(lib, "fmi3" #name)

int main(int argc, char **argv)
{
#if defined(_WIN32)
    _setmode(_fileno(stdout), _O_BINARY);
#endif
    if (argc < 2) return 2;
    FILE *f = fopen(argv[1], "r");
    if (!f) return 2;
    static Item items[MAX_ITEMS];
    static char line[8192], binary[4096], resources[4096], token[256];
    int n = 0;
    double start = 0, step = 0;
    long steps = 0;
    while (fgets(line, sizeof line, f) && n < MAX_ITEMS) {
        Item *it = &items[n];
        if (sscanf(line, "fmu %4095s %4095s %255s", binary, resources, token) == 3) continue;
        if (sscanf(line, "run %lf %lf %ld", &start, &step, &steps) == 3) continue;
        if (sscanf(line, "ramp %u %4095s %lf", &it->vr, it->value, &it->slope) == 3) {
            strcpy(it->kind, "ramp"), n++;
            continue;
        }
        if (sscanf(line, "record %u %zu", &it->vr, &it->count) == 2) {
            strcpy(it->kind, "record"), n++;
            continue;
        }
        if (sscanf(line, "%15s %u %4095[^\n]", it->kind, &it->vr, it->value) == 3) n++;
    }
    fclose(f);
    void *lib = LOAD(binary);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", binary);
        printf("status 4\n");
        return 1;
    }
    BIND(InstantiateCoSimulation); BIND(FreeInstance); BIND(EnterConfigurationMode); BIND(ExitConfigurationMode);
    BIND(EnterInitializationMode); BIND(ExitInitializationMode); BIND(Terminate); BIND(DoStep); BIND(GetFloat64);
    BIND(SetFloat64); BIND(SetInt32); BIND(SetUInt64); BIND(SetBoolean); BIND(SetString);
    fmi3Instance c = InstantiateCoSimulation("host3", token, resources, fmi3False, fmi3False, fmi3False, fmi3False,
                                             NULL, 0, NULL, log_message, NULL);
    if (!c) {
        printf("status 3\n");
        return 1;
    }
    check(EnterConfigurationMode(c), "fmi3EnterConfigurationMode");
    for (int i = 0; i < n; i++)
        if (!strcmp(items[i].kind, "uint64")) {
            fmi3UInt64 v = strtoull(items[i].value, NULL, 10);
            check(SetUInt64(c, &items[i].vr, 1, &v, 1), "fmi3SetUInt64");
        }
    check(ExitConfigurationMode(c), "fmi3ExitConfigurationMode");
    check(EnterInitializationMode(c, fmi3False, 0.0, start, fmi3False, 0.0), "fmi3EnterInitializationMode");
    for (int i = 0; i < n; i++) {
        Item *it = &items[i];
        if (!strcmp(it->kind, "real") || !strcmp(it->kind, "ramp")) {
            double v = strtod(it->value, NULL) + (!strcmp(it->kind, "ramp") ? it->slope * start : 0.0);
            check(SetFloat64(c, &it->vr, 1, &v, 1), "fmi3SetFloat64");
        } else if (!strcmp(it->kind, "int")) {
            fmi3Int32 v = (fmi3Int32)strtol(it->value, NULL, 10);
            check(SetInt32(c, &it->vr, 1, &v, 1), "fmi3SetInt32");
        } else if (!strcmp(it->kind, "bool")) {
            fmi3Boolean v = strtol(it->value, NULL, 10) != 0;
            check(SetBoolean(c, &it->vr, 1, &v, 1), "fmi3SetBoolean");
        } else if (!strcmp(it->kind, "string")) {
            fmi3String v = it->value;
            check(SetString(c, &it->vr, 1, &v, 1), "fmi3SetString");
        }
    }
    check(ExitInitializationMode(c), "fmi3ExitInitializationMode");
    printf("run 1\n");
    static double values[65536];
    for (long k = 0; k <= steps && worst <= fmi3Warning; k++) {
        const double t = start + (double)k * step;
        if (k > 0) {
            for (int i = 0; i < n; i++)
                if (!strcmp(items[i].kind, "ramp")) {
                    double v = strtod(items[i].value, NULL) + items[i].slope * t;
                    check(SetFloat64(c, &items[i].vr, 1, &v, 1), "fmi3SetFloat64");
                }
            fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
            fmi3Float64 last = -1.0;
            check(DoStep(c, t - step, step, fmi3True, &event, &terminate, &early, &last), "fmi3DoStep");
            if (event || terminate || early) {
                fprintf(stderr, "fmi3DoStep asked for an event, to terminate or returned early\n");
                worst = 3;
            }
        }
        printf("%.17g", t);
        for (int i = 0; i < n; i++)
            if (!strcmp(items[i].kind, "record") && items[i].count <= sizeof values / sizeof *values) {
                check(GetFloat64(c, &items[i].vr, 1, values, items[i].count), "fmi3GetFloat64");
                for (size_t j = 0; j < items[i].count; j++) printf(" %.17g", values[j]);
            }
        printf("\n");
    }
    check(Terminate(c), "fmi3Terminate");
    FreeInstance(c);
    printf("status %d\n", worst);
    return 0;
}
