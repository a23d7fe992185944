/*
 * A plain C FMI 2.0 co-simulation host for the tests: dlopen (LoadLibrary on Windows) only, no
 * libpython linked; it builds with gcc for linux64 and with mingw-w64 for win64 (run under Wine
 * by the tests). It reads a plan (argv[1]) of lines
 *   fmu NAME BINARY RESOURCE_URI GUID      an FMU instance
 *   real|int|bool|string NAME VR VALUE     a start value, set in Initialization Mode
 *   connect SRC VR DST VR                  a Real output to a Real input
 *   record NAME VR                         a Real printed at every communication point
 *   run START STEP STEPS REPEAT            simulate: REPEAT times instantiate ... free
 *   clear                                  forget the FMUs, values and connections so far
 *   remove FOLDER                          delete a folder (an extraction, as hosts do)
 *   maps                                   print "libpython K": how many of this process's
 *                                          mappings are a libpython (Linux, /proc/self/maps)
 * and simulates as a Jacobi master: in Initialization Mode, as many exchange passes
 * as there are FMUs (set inputs from the outputs read, read outputs), exit, then at
 * every step set all inputs from the outputs at t and step all FMUs. It prints
 * "run K" then one line "t v1 v2 ..." per point (%.17g), and "status S" at the end
 * (the worst FMI status seen); messages the FMUs log go to stderr.
 */
#if defined(_WIN32)
#define __USE_MINGW_ANSI_STDIO 1
#include <fcntl.h>
#include <io.h>
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#define LOAD_ERROR() "LoadLibrary failed"
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#define LOAD_ERROR() dlerror()
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_FMUS 8
#define MAX_ITEMS 256

typedef struct {
    char name[64], guid[128], uri[4096];
    void *lib;
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_int;
    fmi2SetBooleanTYPE *set_bool;
    fmi2SetStringTYPE *set_string;
    fmi2DoStepTYPE *do_step;
} Fmu;

typedef struct { int fmu; char kind; fmi2ValueReference vr; char value[512]; } Start;
typedef struct { int src; fmi2ValueReference src_vr; int dst; fmi2ValueReference dst_vr; } Conn;
typedef struct { int fmu; fmi2ValueReference vr; } Rec;

static Fmu fmus[MAX_FMUS];
static int n_fmus;
static Start starts[MAX_ITEMS];
static int n_starts;
static Conn conns[MAX_ITEMS];
static int n_conns;
static Rec recs[MAX_ITEMS];
static int n_recs;
static int worst;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env; (void)category;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s %d] ", name, (int)status);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static int find(const char *name)
{
    for (int i = 0; i < n_fmus; ++i)
        if (!strcmp(fmus[i].name, name)) return i;
    fprintf(stderr, "plan: unknown FMU %s\n", name);
    exit(2);
}

static void *sym(Fmu *f, const char *name)
{
    void *p = SYMBOL(f->lib, name);
    if (!p) { fprintf(stderr, "%s: no symbol %s\n", f->name, name); exit(2); }
    return p;
}

static void check(fmi2Status s, const char *what, Fmu *f)
{
    if ((int)s > worst) worst = (int)s;
    if (s > fmi2Warning) {
        fprintf(stderr, "%s of %s returned %d\n", what, f->name, (int)s);
        printf("status %d\n", worst);
        exit(1);
    }
}

static void exchange(void)
{
    for (int k = 0; k < n_conns; ++k) {
        fmi2Real v;
        Conn *c = &conns[k];
        check(fmus[c->src].get_real(fmus[c->src].c, &c->src_vr, 1, &v), "fmi2GetReal", &fmus[c->src]);
        check(fmus[c->dst].set_real(fmus[c->dst].c, &c->dst_vr, 1, &v), "fmi2SetReal", &fmus[c->dst]);
    }
}

static void record(double t)
{
    printf("%.17g", t);
    for (int k = 0; k < n_recs; ++k) {
        fmi2Real v;
        check(fmus[recs[k].fmu].get_real(fmus[recs[k].fmu].c, &recs[k].vr, 1, &v), "fmi2GetReal",
              &fmus[recs[k].fmu]);
        printf(" %.17g", v);
    }
    printf("\n");
}

static void simulate(double start, double step, long steps)
{
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    for (int i = 0; i < n_fmus; ++i) {
        Fmu *f = &fmus[i];
        f->c = f->instantiate(f->name, fmi2CoSimulation, f->guid, f->uri, &cb, fmi2False, fmi2False);
        if (!f->c) { fprintf(stderr, "fmi2Instantiate of %s failed\n", f->name); printf("status 3\n"); exit(1); }
        check(f->setup(f->c, fmi2False, 0.0, start, fmi2False, 0.0), "fmi2SetupExperiment", f);
        check(f->enter(f->c), "fmi2EnterInitializationMode", f);
    }
    for (int k = 0; k < n_starts; ++k) {
        Start *s = &starts[k];
        Fmu *f = &fmus[s->fmu];
        if (s->kind == 'r') { fmi2Real v = strtod(s->value, NULL); check(f->set_real(f->c, &s->vr, 1, &v), "fmi2SetReal", f); }
        if (s->kind == 'i') { fmi2Integer v = atoi(s->value); check(f->set_int(f->c, &s->vr, 1, &v), "fmi2SetInteger", f); }
        if (s->kind == 'b') { fmi2Boolean v = atoi(s->value); check(f->set_bool(f->c, &s->vr, 1, &v), "fmi2SetBoolean", f); }
        if (s->kind == 's') { fmi2String v = s->value; check(f->set_string(f->c, &s->vr, 1, &v), "fmi2SetString", f); }
    }
    for (int pass = 0; pass < n_fmus; ++pass) exchange();
    for (int i = 0; i < n_fmus; ++i) check(fmus[i].exit_(fmus[i].c), "fmi2ExitInitializationMode", &fmus[i]);
    record(start);
    for (long n = 0; n < steps; ++n) {
        double t = start + n * step;
        exchange();
        for (int i = 0; i < n_fmus; ++i) check(fmus[i].do_step(fmus[i].c, t, step, fmi2True), "fmi2DoStep", &fmus[i]);
        record(start + (n + 1) * step);
    }
    for (int i = 0; i < n_fmus; ++i) {
        check(fmus[i].terminate(fmus[i].c), "fmi2Terminate", &fmus[i]);
        fmus[i].free_instance(fmus[i].c);
    }
}

/* How many of this process's mappings are a libpython (0 where /proc/self/maps is not). */
static int python_mappings(void)
{
    FILE *maps = fopen("/proc/self/maps", "r");
    char line[8192];
    int count = 0;
    if (!maps) return 0;
    while (fgets(line, sizeof line, maps))
        if (strstr(line, "libpython")) ++count;
    fclose(maps);
    return count;
}

int main(int argc, char **argv)
{
#if defined(_WIN32)
    _setmode(_fileno(stdout), _O_BINARY);  /* \n line ends */
#endif
    if (argc < 2) { fprintf(stderr, "usage: host PLAN\n"); return 2; }
    FILE *plan = fopen(argv[1], "r");
    if (!plan) { perror(argv[1]); return 2; }
    char line[8192];
    while (fgets(line, sizeof line, plan)) {
        char a[64], b[64], c[4096], d[4096], e[128];
        line[strcspn(line, "\n")] = 0;
        if (sscanf(line, "fmu %63s %4095s %4095s %127s", a, c, d, e) == 4) {
            Fmu *f = &fmus[n_fmus++];
            snprintf(f->name, sizeof f->name, "%s", a);
            snprintf(f->uri, sizeof f->uri, "%s", d);
            snprintf(f->guid, sizeof f->guid, "%s", e);
            f->lib = LOAD(c);
            if (!f->lib) { fprintf(stderr, "cannot load %s: %s\n", c, LOAD_ERROR()); return 2; }
            f->instantiate = sym(f, "fmi2Instantiate");
            f->free_instance = sym(f, "fmi2FreeInstance");
            f->setup = sym(f, "fmi2SetupExperiment");
            f->enter = sym(f, "fmi2EnterInitializationMode");
            f->exit_ = sym(f, "fmi2ExitInitializationMode");
            f->terminate = sym(f, "fmi2Terminate");
            f->get_real = sym(f, "fmi2GetReal");
            f->set_real = sym(f, "fmi2SetReal");
            f->set_int = sym(f, "fmi2SetInteger");
            f->set_bool = sym(f, "fmi2SetBoolean");
            f->set_string = sym(f, "fmi2SetString");
            f->do_step = sym(f, "fmi2DoStep");
        } else if ((!strncmp(line, "real ", 5) || !strncmp(line, "int ", 4) || !strncmp(line, "bool ", 5) ||
                    !strncmp(line, "string ", 7)) &&
                   sscanf(line, "%*s %63s %u %511[^\n]", a, &starts[n_starts].vr, starts[n_starts].value) == 3) {
            starts[n_starts].fmu = find(a);
            starts[n_starts++].kind = line[0];
        } else if (sscanf(line, "connect %63s %u %63s %u", a, &conns[n_conns].src_vr, b, &conns[n_conns].dst_vr) == 4) {
            conns[n_conns].src = find(a);
            conns[n_conns++].dst = find(b);
        } else if (sscanf(line, "record %63s %u", a, &recs[n_recs].vr) == 2) {
            recs[n_recs++].fmu = find(a);
        } else if (!strcmp(line, "maps")) {
            printf("libpython %d\n", python_mappings());
        } else if (!strcmp(line, "clear")) {
            n_fmus = n_starts = n_conns = n_recs = 0;  /* the libraries stay loaded, as in most hosts */
        } else if (sscanf(line, "remove %4095s", c) == 1) {
            char cmd[4200];
            snprintf(cmd, sizeof cmd, "rm -rf '%s'", c);
            if (system(cmd) != 0) { fprintf(stderr, "cannot remove %s\n", c); return 2; }
        } else {
            double start, step;
            long steps;
            int repeat;
            if (sscanf(line, "run %lf %lf %ld %d", &start, &step, &steps, &repeat) == 4) {
                for (int k = 0; k < repeat; ++k) {
                    printf("run %d\n", k);
                    simulate(start, step, steps);
                }
            }
        }
    }
    printf("status %d\n", worst);
    return 0;
}
