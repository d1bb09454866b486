/* Option parsing, study loading, error reporting and provenance. */
#include "common.h"

#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "spurdyn/output.h"
#include "spurdyn/simulate.h"
#include "spurdyn/version.h"

void cli_print_help(const cli_command *cmd, FILE *f)
{
    fprintf(f, "usage: spurdyn %s [STUDY.ini] [--set section.key=value]... [options]\n\n%s\n\n",
            cmd->name, cmd->description);
    fprintf(f, "STUDY.ini        study file (INI); without it the built-in case A (chaari)\n"
               "--set K=V        override study key K (e.g. --set gear.x1=0.2); repeatable,\n"
               "                 applied after the file in the order given\n"
               "--json           print one JSON object on stdout instead of the text report\n"
               "--out DIR        write CSV files, SVG/PNG figures, study.ini and manifest.json\n"
               "                 to DIR (created if missing; written atomically)\n"
               "--dump-study     print the resolved study (every key) as INI and exit\n"
               "--quiet          no progress or warnings on stderr\n"
               "--help           this text\n");
    for (const cli_extra_option *e = cmd->extra; e && e->name; e++) {
        char head[64];
        snprintf(head, sizeof head, "%s%s%s", e->name, e->arg ? " " : "", e->arg ? e->arg : "");
        fprintf(f, "%-16s %s\n", head, e->help);
    }
    fprintf(f,
            "\nStudy keys and units: spurdyn %s --dump-study (every key, its unit and range).\n"
            "Exit status: 0 success, 1 run-time failure, 2 bad input (nothing is written).\n",
            cmd->name);
}

int cli_parse(const cli_command *cmd, int argc, char **argv, cli_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->command = cmd->name;
    size_t used =
        (size_t)snprintf(opt->command_line, sizeof opt->command_line, "spurdyn %s", cmd->name);
    for (int i = 0; i < argc && used < sizeof opt->command_line; i++)
        used += (size_t)snprintf(opt->command_line + used, sizeof opt->command_line - used, " %s",
                                 argv[i]);
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            cli_print_help(cmd, stdout);
            return EXIT_OK;
        } else if (!strcmp(a, "--json")) {
            opt->json = true;
        } else if (!strcmp(a, "--dump-study")) {
            opt->dump_study = true;
        } else if (!strcmp(a, "--quiet")) {
            opt->quiet = true;
        } else if (!strcmp(a, "--set") || !strcmp(a, "--out")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "spurdyn: error: %s needs a value\n", a);
                return EXIT_INPUT;
            }
            if (a[2] == 'o') {
                opt->out_dir = argv[++i];
            } else if (opt->nsets >= CLI_MAX_SETS) {
                fprintf(stderr, "spurdyn: error: more than %d --set overrides\n", CLI_MAX_SETS);
                return EXIT_INPUT;
            } else {
                opt->sets[opt->nsets++] = argv[++i];
            }
        } else if (!strncmp(a, "--set=", 6) && opt->nsets < CLI_MAX_SETS) {
            opt->sets[opt->nsets++] = a + 6;
        } else if (!strncmp(a, "--out=", 6)) {
            opt->out_dir = a + 6;
        } else if (a[0] == '-' && a[1] == '-') {
            const cli_extra_option *e = cmd->extra;
            for (; e && e->name; e++)
                if (!strcmp(a, e->name))
                    break;
            if (!e || !e->name) {
                fprintf(stderr,
                        "spurdyn: error: unknown option '%s' for '%s' (see spurdyn %s "
                        "--help)\n",
                        a, cmd->name, cmd->name);
                return EXIT_INPUT;
            }
            if (e->arg) {
                if (i + 1 >= argc) {
                    fprintf(stderr, "spurdyn: error: %s needs a value (%s)\n", a, e->arg);
                    return EXIT_INPUT;
                }
                *e->value = argv[++i];
            } else {
                *e->value = "1";
            }
        } else if (!opt->study_path) {
            opt->study_path = a;
        } else {
            fprintf(stderr, "spurdyn: error: more than one study file ('%s' and '%s')\n",
                    opt->study_path, a);
            return EXIT_INPUT;
        }
    }
    return -1;
}

/* A file's text, or NULL with errno set, or *why when it is not a regular
 * file (a FIFO or device would block or never end; opened without
 * blocking, so that the check comes before any read). */
char *cli_read_file(const char *path, size_t *len, const char **why)
{
    *why = NULL;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return NULL;
    struct stat sb;
    if (fstat(fd, &sb)) {
        close(fd);
        return NULL;
    }
    if (!S_ISREG(sb.st_mode)) {
        *why = S_ISDIR(sb.st_mode)    ? "it is a folder, not a study file"
               : S_ISFIFO(sb.st_mode) ? "it is a FIFO (named pipe), not a regular file"
                                      : "it is not a regular file (a device or socket)";
        close(fd);
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        close(fd);
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
        if (n == cap) {
            if (cap > (64u << 20)) { /* a study is small: refuse anything over 64 MiB */
                free(buf);
                buf = NULL;
                errno = EFBIG;
                break;
            }
            char *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                buf = NULL;
            }
            buf = nb;
        }
    }
    if (buf && ferror(f)) {
        int e = errno;
        free(buf);
        buf = NULL;
        errno = e ? e : EIO;
    }
    fclose(f);
    if (buf)
        buf[n] = '\0'; /* the reads stop with room left: a string for the parsers */
    *len = n;
    return buf;
}

static bool key_from_set(const cli_options *opt, const char *key, const char **which)
{
    size_t kl = strlen(key);
    for (int i = opt->nsets - 1; i >= 0; i--) {
        const char *s = opt->sets[i];
        while (*s == ' ')
            s++;
        if (!strncmp(s, key, kl) && (s[kl] == '=' || s[kl] == ' ')) {
            *which = opt->sets[i];
            return true;
        }
    }
    return false;
}

/* A diagnostic naming several keys (a comma-separated list, the keys that
 * together caused it): the error is located at the first of them the user
 * set (a study line or a --set), and names the ones the user set. */
static void report_keys(const cli_options *opt, const spurdyn_study *study,
                        const spurdyn_diagnostic *diag)
{
    const char *file = opt->study_path ? opt->study_path : "built-in case A";
    char buf[sizeof diag->key], names[sizeof diag->key + 64] = "", origin[1200] = "";
    snprintf(buf, sizeof buf, "%s", diag->key);
    size_t used = 0;
    char *save = NULL;
    for (char *k = strtok_r(buf, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
        const int line = study ? spurdyn_study_key_line(study, k) : 0;
        const char *set = NULL;
        if (line <= 0 && !key_from_set(opt, k, &set))
            continue;
        if (!origin[0]) {
            if (line > 0)
                snprintf(origin, sizeof origin, "%s:%d: ", file, line);
            else
                snprintf(origin, sizeof origin, "--set %s: ", set);
        }
        used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "", k);
        if (used >= sizeof names)
            break;
    }
    if (!origin[0] && opt->study_path)
        snprintf(origin, sizeof origin, "%s: ", file);
    fprintf(stderr, "spurdyn: error: %s%s%s%s (it depends on", origin, names, names[0] ? ": " : "",
            diag->message);
    snprintf(buf, sizeof buf, "%s", diag->key);
    save = NULL;
    int n = 0;
    for (char *k = strtok_r(buf, ",", &save); k; k = strtok_r(NULL, ",", &save))
        fprintf(stderr, "%s %s", n++ ? "," : "", k);
    fprintf(stderr, ")\n");
}

void cli_report(const cli_options *opt, const spurdyn_study *study, spurdyn_status st,
                const spurdyn_diagnostic *reported)
{
    /* the modules below the study name parameters: report their keys */
    spurdyn_diagnostic named = *reported;
    spurdyn_study_name_keys(NULL, &named);
    const spurdyn_diagnostic *diag = &named;
    const char *file = opt->study_path ? opt->study_path : "built-in case A";
    const char *set = NULL;
    int line = diag->line;
    if (strchr(diag->key, ',')) {
        report_keys(opt, study, diag);
        return;
    }
    if (line == 0 && study && diag->key[0])
        line = spurdyn_study_key_line(study, diag->key);
    char origin[1200];
    if (line > 0)
        snprintf(origin, sizeof origin, "%s:%d: ", file, line);
    else if (diag->key[0] && key_from_set(opt, diag->key, &set))
        snprintf(origin, sizeof origin, "--set %s: ", set);
    else if (diag->key[0] && opt->study_path)
        snprintf(origin, sizeof origin, "%s: ", file);
    else
        origin[0] = '\0';
    fprintf(stderr, "spurdyn: error: %s%s%s%s\n", origin, diag->key[0] ? diag->key : "",
            diag->key[0] ? ": " : "",
            diag->message[0] ? diag->message : spurdyn_status_message(st));
}

/* The measured profile deviations the study names, read once and kept to
 * the end of the process (every case of the run borrows them). */
static spurdyn_measured_profiles *measured;
static char *measured_text; /* the file as read: --out folders keep a copy */

static void free_measured(void)
{
    spurdyn_measured_profiles_free(measured);
    measured = NULL;
    free(measured_text);
    measured_text = NULL;
}

int cli_study_path(const cli_options *opt, const spurdyn_study *s, const char *key, char *out,
                   size_t size)
{
    char folder[4096] = "";
    const char *slash = opt->study_path ? strrchr(opt->study_path, '/') : NULL;
    if (slash)
        snprintf(folder, sizeof folder, "%.*s", (int)(slash - opt->study_path), opt->study_path);
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_status st = spurdyn_study_path(s, key, folder, out, size, &diag);
    if (st)
        fprintf(stderr, "spurdyn: error: %s: %s\n", key, diag.message);
    return st ? EXIT_INPUT : EXIT_OK;
}

/* Reads errors.measured_file (spurdyn_study_path) and gives its curves to
 * the study. */
static int load_measured(const cli_options *opt, spurdyn_study *s)
{
    char name[SPURDYN_LIST_MAX + 1], path[4096];
    if (!spurdyn_study_value_text(s, "errors.measured_file", name, sizeof name) ||
        !strcmp(name, "none"))
        return EXIT_OK;
    int rc = cli_study_path(opt, s, "errors.measured_file", path, sizeof path);
    if (rc)
        return rc;
    size_t len;
    const char *why;
    char *text = cli_read_file(path, &len, &why);
    if (!text) {
        fprintf(stderr, "spurdyn: error: errors.measured_file: cannot read '%s': %s\n", path,
                why ? why : strerror(errno));
        return EXIT_INPUT;
    }
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_measured_profiles *m = NULL;
    spurdyn_status st = spurdyn_measured_profiles_parse(text, &m, &diag);
    if (st) {
        free(text);
        fprintf(stderr, "spurdyn: error: %s: %s\n", path, diag.message);
        return EXIT_INPUT;
    }
    free_measured();
    measured = m;
    measured_text = text;
    static bool registered;
    if (!registered)
        registered = atexit(free_measured) == 0;
    if (!opt->quiet && spurdyn_measured_profiles_ignored(m))
        fprintf(stderr,
                "spurdyn: note: %s: %d coast-flank rows left out (the load is on the drive "
                "flanks)\n",
                path, spurdyn_measured_profiles_ignored(m));
    spurdyn_study_set_measured(s, measured);
    return EXIT_OK;
}

int cli_load_study(const cli_options *opt, spurdyn_study **out)
{
    spurdyn_study *s;
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    if (spurdyn_study_create(&s)) {
        fprintf(stderr, "spurdyn: error: out of memory\n");
        return EXIT_RUNTIME;
    }
    if (opt->study_path) {
        size_t len;
        const char *why;
        char *text = cli_read_file(opt->study_path, &len, &why);
        if (!text) {
            fprintf(stderr, "spurdyn: error: cannot read study file '%s': %s\n", opt->study_path,
                    why ? why : strerror(errno));
            spurdyn_study_destroy(s);
            return EXIT_INPUT;
        }
        spurdyn_status st = spurdyn_study_parse(s, text, len, &diag);
        free(text);
        if (st) {
            cli_report(opt, NULL, st, &diag);
            spurdyn_study_destroy(s);
            return EXIT_INPUT;
        }
    }
    for (int i = 0; i < opt->nsets; i++) {
        spurdyn_diagnostic_clear(&diag);
        spurdyn_status st = spurdyn_study_assign(s, opt->sets[i], &diag);
        if (st) {
            fprintf(stderr, "spurdyn: error: --set %s: %s%s%s\n", opt->sets[i],
                    diag.key[0] ? diag.key : "", diag.key[0] ? ": " : "", diag.message);
            spurdyn_study_destroy(s);
            return EXIT_INPUT;
        }
    }
    int rc = load_measured(opt, s);
    if (!rc && !opt->dump_study) /* a dump resolves nothing */
        rc = cli_load_fe(opt, s);
    if (rc) {
        spurdyn_study_destroy(s);
        return rc;
    }
    *out = s;
    return EXIT_OK;
}

int cli_resolve(const cli_options *opt, const spurdyn_study *study, spurdyn_study_config *cfg)
{
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_status st = spurdyn_study_resolve(study, cfg, &diag);
    if (st) {
        cli_report(opt, study, st, &diag);
        return EXIT_INPUT;
    }
    return EXIT_OK;
}

int cli_fail(const cli_options *opt, const spurdyn_study *study, spurdyn_status st,
             const spurdyn_diagnostic *diag)
{
    cli_report(opt, study, st, diag);
    return st == SPURDYN_ERR_NOMEM || st == SPURDYN_ERR_NUMERIC ? EXIT_RUNTIME : EXIT_INPUT;
}

int cli_design_build(const cli_options *opt, const spurdyn_study *study, cli_design *d)
{
    memset(d, 0, sizeof *d);
    int rc = cli_resolve(opt, study, &d->cfg);
    if (rc)
        return rc;
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_status st = spurdyn_case_build(&d->cfg.base, NULL, NULL, &d->m, &diag);
    if (!opt->quiet && d->m.has_geometry && st != SPURDYN_ERR_GEOMETRY)
        for (int i = 0; i < SPURDYN_CHECK_COUNT; i++) {
            const spurdyn_check *k = &d->m.geometry.checks[i];
            if (!k->is_error && !k->passed)
                fprintf(stderr, "spurdyn: warning: %s: %.4g is below %.4g\n", k->name, k->value,
                        k->limit);
        }
    if (st)
        return cli_fail(opt, study, st, &diag);
    if (!opt->quiet) {
        spurdyn_diagnostic adv[8];
        int n = spurdyn_contact_advisories(d->m.contact, d->cfg.base.torque, adv, 8);
        for (int i = 0; i < n; i++) {
            spurdyn_study_name_keys(study, &adv[i]);
            fprintf(stderr, "spurdyn: warning: %s: %s\n", adv[i].key, adv[i].message);
        }
    }
    return EXIT_OK;
}

void cli_design_free(cli_design *d)
{
    spurdyn_case_model_free(&d->m);
    memset(d, 0, sizeof *d);
}

/* The resolved study as study.ini; with measured deviations their file as
 * measured_deviations.csv beside it, with a finite-element stiffness table
 * that table, and study.ini naming these copies, so the folder reruns on
 * its own. */
static int write_study(const spurdyn_study *study, spurdyn_output *out)
{
    spurdyn_study *copy = NULL;
    const char *fe_name;
    const char *fe_text = cli_fe_table(&fe_name);
    const bool with_file =
        (measured_text || fe_text) && spurdyn_study_copy(study, &copy) == SPURDYN_OK;
    if (with_file && measured_text &&
        (spurdyn_study_set(copy, "errors.measured_file", "measured_deviations.csv", 0, NULL) ||
         spurdyn_output_text(out, "measured_deviations.csv", measured_text))) {
        spurdyn_study_destroy(copy);
        return EXIT_RUNTIME;
    }
    if (with_file && fe_text &&
        (spurdyn_study_set(copy, "mesh.fe_cache", ".", 0, NULL) ||
         spurdyn_output_text(out, fe_name, fe_text))) {
        spurdyn_study_destroy(copy);
        return EXIT_RUNTIME;
    }
    char *dump = spurdyn_study_dump(with_file ? copy : study);
    spurdyn_study_destroy(copy);
    const int rc = !dump || spurdyn_output_text(out, "study.ini", dump) ? EXIT_RUNTIME : EXIT_OK;
    free(dump);
    return rc;
}

static int write_provenance(const cli_options *opt, const spurdyn_study *study, spurdyn_output *out)
{
    if (write_study(study, out))
        return EXIT_RUNTIME;
    const char *const fields[] = {"command",
                                  opt->command_line,
                                  "study",
                                  opt->study_path ? opt->study_path : "built-in case A (chaari)",
                                  "resolved_study",
                                  "study.ini",
                                  "spurdyn_version",
                                  SPURDYN_VERSION_STRING,
                                  NULL};
    return spurdyn_output_manifest(out, fields) ? EXIT_RUNTIME : EXIT_OK;
}

int cli_print_json(json_t *j)
{
    char *text =
        j ? json_dumps(j, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(j);
    return cli_print_text(text);
}

void cli_progress_start(cli_progress *p, bool quiet)
{
    *p = (cli_progress){.quiet = quiet, .tty = isatty(STDERR_FILENO) == 1, .t0 = omp_get_wtime()};
    p->last = p->t0; /* the first line after one interval: its time left means something */
}

double cli_progress_elapsed(const cli_progress *p)
{
    return omp_get_wtime() - p->t0;
}

void cli_progress_line(cli_progress *p, bool final, long done, long total, const char *fmt, ...)
{
    const double t = omp_get_wtime();
    if (p->quiet || (!final && t - p->last < (p->tty ? 0.5 : 10.0)))
        return;
    p->last = t;
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    const double el = t - p->t0;
    char left[64] = "";
    if (total > 0 && done > 0 && done < total)
        snprintf(left, sizeof left, ", about %.0f s left",
                 el / (double)done * (double)(total - done));
    if (p->tty) {
        fprintf(stderr, "\r%s, %.1f s%s   ", line, el, left);
        p->open = true;
        if (final)
            cli_progress_end(p);
    } else {
        fprintf(stderr, "%s, %.1f s%s\n", line, el, left);
    }
}

void cli_progress_end(cli_progress *p)
{
    if (p->open)
        fputc('\n', stderr);
    p->open = false;
}

int cli_print_text(char *text)
{
    if (!text)
        return EXIT_RUNTIME;
    puts(text);
    free(text);
    return EXIT_OK;
}

int cli_number(const char *option, const char *text, double lo, double hi, double *out)
{
    char *end;
    double v = text ? strtod(text, &end) : (double)NAN;
    if (!text || end == text || *end || !isfinite(v) || v < lo || v > hi) {
        fprintf(stderr, "spurdyn: error: %s '%s': expected a number in [%g, %g]\n", option,
                text ? text : "", lo, hi);
        return EXIT_INPUT;
    }
    *out = v;
    return EXIT_OK;
}

volatile sig_atomic_t cli_interrupted = 0;

static void on_signal(int sig)
{
    cli_interrupted = sig;
}

void cli_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    /* a file-size limit (ulimit -f) makes a write fail with EFBIG, which
     * is reported with the file, instead of killing the process */
    signal(SIGXFSZ, SIG_IGN);
}

const char *cli_signal_name(void)
{
    return cli_interrupted == SIGTERM ? "SIGTERM" : "SIGINT";
}

int cli_stopped(const cli_options *opt)
{
    fprintf(stderr,
            "spurdyn: interrupted by %s: the run stopped before it finished; nothing was "
            "written%s%s\n",
            cli_signal_name(), opt->out_dir ? " to " : "", opt->out_dir ? opt->out_dir : "");
    return EXIT_INTERRUPTED;
}

int cli_write_outputs(const cli_options *opt, const spurdyn_study *study, cli_stage_fn stage,
                      const void *ctx)
{
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_output *out;
    if (spurdyn_output_begin(opt->out_dir, &out, &diag)) {
        fprintf(stderr, "spurdyn: error: --out %s: %s\n", opt->out_dir, diag.message);
        return EXIT_INPUT;
    }
    if (stage(out, ctx) || write_provenance(opt, study, out)) {
        fprintf(stderr, "spurdyn: error: %s; nothing was written to '%s'\n",
                spurdyn_output_error(out), opt->out_dir);
        spurdyn_output_abort(out);
        return EXIT_RUNTIME;
    }
    if (spurdyn_output_commit(out, &diag)) {
        fprintf(stderr, "spurdyn: error: %s\n", diag.message);
        return EXIT_RUNTIME;
    }
    return EXIT_OK;
}

static int flags_to_keys(const cli_options *opt, spurdyn_study *study, const cli_flag_key *map)
{
    (void)opt;
    for (const cli_flag_key *m = map; m->flag; m++) {
        if (!m->value)
            continue;
        spurdyn_diagnostic diag;
        spurdyn_diagnostic_clear(&diag);
        if (spurdyn_study_set(study, m->key, m->value, 0, &diag)) {
            fprintf(stderr, "spurdyn: error: %s %s (the key %s): %s\n", m->flag, m->value, m->key,
                    diag.message);
            return EXIT_INPUT;
        }
    }
    return EXIT_OK;
}

int cli_design_with_flags(const cli_options *opt, spurdyn_study *study, const cli_flag_key *map,
                          cli_design *d)
{
    int rc = flags_to_keys(opt, study, map);
    if (rc)
        return rc;
    if ((rc = cli_design_build(opt, study, d)))
        cli_design_free(d);
    return rc;
}
