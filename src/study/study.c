/* Study files: parsing (libinih), overrides, validation, dump, resolve. */
#include "spurdyn/study.h"

#include <ctype.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "keys.h"
#include "spurdyn/version.h"

#define MAX_LINE 190

#include "study_internal.h"

/* ---- value parsing ---------------------------------------------------- */

static void format_range(const spurdyn_key_info *k, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    if (k->kind == SPURDYN_KEY_CHOICE || k->kind == SPURDYN_KEY_REAL_OR_CHOICE) {
        used += (size_t)snprintf(buf, n, "one of ");
        for (int i = 0; k->choices[i] && used < n; i++)
            used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", k->choices[i]);
        if (k->kind == SPURDYN_KEY_CHOICE)
            return;
        if (used < n)
            used += (size_t)snprintf(buf + used, n - used, ", or ");
    }
    if (used >= n)
        return;
    switch (k->kind) {
    case SPURDYN_KEY_INT:
        snprintf(buf + used, n - used, "a whole number in [%.17g, %.17g]", k->min, k->max);
        break;
    case SPURDYN_KEY_REAL:
    case SPURDYN_KEY_REAL_OR_CHOICE:
        snprintf(buf + used, n - used, "a number in [%g, %g]%s%s", k->min, k->max,
                 *k->unit ? " " : "", k->unit);
        break;
    case SPURDYN_KEY_BOOL:
        snprintf(buf + used, n - used, "true or false");
        break;
    case SPURDYN_KEY_TEXT:
        snprintf(buf + used, n - used,
                 "1 to 63 letters, digits, '-', '_' or '.', starting with a letter or digit");
        break;
    case SPURDYN_KEY_LIST:
        snprintf(buf + used, n - used,
                 "up to %d characters: words and numbers separated by ',', ranges "
                 "start:step:stop",
                 SPURDYN_LIST_MAX);
        break;
    case SPURDYN_KEY_PATH:
        snprintf(buf + used, n - used,
                 "a path of up to %d letters, digits, '-', '_', '.', '+' or '/'", SPURDYN_LIST_MAX);
        break;
    case SPURDYN_KEY_CHOICE:
        break;
    }
}

static spurdyn_status bad_value(const spurdyn_key_info *k, const char *text, const char *why,
                                int line, spurdyn_diagnostic *diag)
{
    char range[200];
    format_range(k, range, sizeof range);
    char key[64];
    snprintf(key, sizeof key, "%s.%s", k->section, k->name);
    spurdyn_status st = spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, key,
                                               "value '%.40s' %s; expected %s", text, why, range);
    if (diag)
        diag->line = line;
    return st;
}

/* Shortest %g text that reads back as exactly v. */
/* The shortest text that reads back as v; plain digits (20, not 2e+01)
 * between 1e-4 and 1e6, where a reader expects them. */
static void format_real(double v, char *buf, size_t n)
{
    const bool plain = fabs(v) >= 1e-4 && fabs(v) < 1e6;
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v && !(plain && strchr(buf, 'e')))
            return;
    }
}

static int match_choice(const char *const *choices, const char *text)
{
    for (int i = 0; choices && choices[i]; i++)
        if (!strcasecmp(choices[i], text))
            return i;
    return -1;
}

static bool parse_number(const char *text, double *out)
{
    char *end;
    if (!*text)
        return false;
    double v = strtod(text, &end);
    while (isspace((unsigned char)*end))
        end++;
    if (*end)
        return false;
    *out = v;
    return true;
}

static spurdyn_status parse_value(const spurdyn_key_info *k, const char *text, int line,
                                  study_value *out, spurdyn_diagnostic *diag)
{
    study_value v = {.num = NAN, .choice = -1, .text = ""};
    double x;
    switch (k->kind) {
    case SPURDYN_KEY_INT:
    case SPURDYN_KEY_REAL:
        if (!parse_number(text, &x))
            return bad_value(k, text, "is not a number", line, diag);
        if (!isfinite(x))
            return bad_value(k, text, "is not finite", line, diag);
        if (k->kind == SPURDYN_KEY_INT && x != floor(x))
            return bad_value(k, text, "is not a whole number", line, diag);
        if (!(x >= k->min && x <= k->max))
            return bad_value(k, text, "is out of range", line, diag);
        v.num = x;
        break;
    case SPURDYN_KEY_REAL_OR_CHOICE:
        v.choice = match_choice(k->choices, text);
        if (v.choice >= 0)
            break;
        if (!parse_number(text, &x))
            return bad_value(k, text, "is neither a number nor a known word", line, diag);
        if (!isfinite(x))
            return bad_value(k, text, "is not finite", line, diag);
        if (!(x >= k->min && x <= k->max))
            return bad_value(k, text, "is out of range", line, diag);
        v.num = x;
        break;
    case SPURDYN_KEY_CHOICE:
        v.choice = match_choice(k->choices, text);
        if (v.choice < 0) {
            char advice[96], why[128];
            spurdyn_study_word_advice(k->choices, text, advice, sizeof advice);
            snprintf(why, sizeof why, "is not a known word%s%s", *advice ? " (" : "", advice);
            if (*advice)
                strcat(why, ")");
            return bad_value(k, text, why, line, diag);
        }
        break;
    case SPURDYN_KEY_BOOL: {
        static const char *const truth[] = {"false", "true", "no", "yes", "off",
                                            "on",    "0",    "1",  NULL};
        int i = match_choice(truth, text);
        if (i < 0)
            return bad_value(k, text, "is not true or false", line, diag);
        v.choice = i % 2;
        v.num = i % 2;
        break;
    }
    case SPURDYN_KEY_TEXT: {
        size_t n = strlen(text);
        if (n == 0 || n > 63)
            return bad_value(k, text, "has the wrong length", line, diag);
        for (size_t i = 0; i < n; i++)
            if (!isalnum((unsigned char)text[i]) && !strchr("-_.", text[i]))
                return bad_value(k, text, "has a character that is not allowed", line, diag);
        /* a study's name is a folder name under results/: never ".", ".." or
         * hidden, and no key or word starts otherwise */
        if (!isalnum((unsigned char)text[0]))
            return bad_value(k, text, "does not start with a letter or digit", line, diag);
        memcpy(v.text, text, n + 1);
        break;
    }
    case SPURDYN_KEY_LIST: {
        size_t n = strlen(text);
        if (n == 0 || n > SPURDYN_LIST_MAX)
            return bad_value(k, text, "has the wrong length", line, diag);
        for (size_t i = 0; i < n; i++)
            if (!isalnum((unsigned char)text[i]) && !strchr("-_.+,: ", text[i]))
                return bad_value(k, text, "has a character that is not allowed", line, diag);
        /* every item between commas has something in it */
        for (size_t i = 0, item = 0; i <= n; i++) {
            if (i < n && text[i] != ',') {
                item += text[i] != ' ';
                continue;
            }
            if (!item)
                return bad_value(k, text, "has an empty item (two commas, or one at an end)", line,
                                 diag);
            item = 0;
        }
        memcpy(v.text, text, n + 1);
        break;
    }
    case SPURDYN_KEY_PATH: {
        size_t n = strlen(text);
        if (n == 0 || n > SPURDYN_LIST_MAX)
            return bad_value(k, text, "has the wrong length", line, diag);
        for (size_t i = 0; i < n; i++)
            if (!isalnum((unsigned char)text[i]) && !strchr("-_./+", text[i]))
                return bad_value(k, text, "has a character that is not allowed", line, diag);
        if (text[0] == '-')
            return bad_value(k, text, "starts with '-'", line, diag);
        memcpy(v.text, text, n + 1);
        break;
    }
    }
    *out = v;
    return SPURDYN_OK;
}

static void value_text(const spurdyn_key_info *k, const study_value *v, char *buf, size_t n)
{
    switch (k->kind) {
    case SPURDYN_KEY_INT:
        snprintf(buf, n, "%.0f", v->num);
        break;
    case SPURDYN_KEY_REAL:
        format_real(v->num, buf, n);
        break;
    case SPURDYN_KEY_REAL_OR_CHOICE:
        if (v->choice >= 0)
            snprintf(buf, n, "%s", k->choices[v->choice]);
        else
            format_real(v->num, buf, n);
        break;
    case SPURDYN_KEY_CHOICE:
        snprintf(buf, n, "%s", k->choices[v->choice]);
        break;
    case SPURDYN_KEY_BOOL:
        snprintf(buf, n, "%s", v->choice ? "true" : "false");
        break;
    case SPURDYN_KEY_TEXT:
    case SPURDYN_KEY_LIST:
    case SPURDYN_KEY_PATH:
        snprintf(buf, n, "%s", v->text);
        break;
    }
}

/* ---- study object ----------------------------------------------------- */

static spurdyn_status set_default(spurdyn_study *s, int i, const char *text)
{
    return parse_value(&spurdyn_key_table[i], text, 0, &s->v[i], NULL);
}

/* Loads case `which` (0 chaari, 1 dias) into every key not set explicitly. */
static spurdyn_status apply_case(spurdyn_study *s, int which)
{
    spurdyn_status st;
    for (int i = 0; i < SPURDYN_KEY_COUNT; i++)
        if (!s->is_explicit[i] && i != SPURDYN_KEY_STUDY_CASE &&
            (st = set_default(s, i, spurdyn_key_table[i].default_text)))
            return st;
    if (which == 1)
        for (int j = 0; spurdyn_case_dias[j]; j += 2) {
            int i = spurdyn_study_key_find(spurdyn_case_dias[j]);
            if (i < 0)
                return SPURDYN_ERR_INVALID_ARG;
            if (!s->is_explicit[i] && (st = set_default(s, i, spurdyn_case_dias[j + 1])))
                return st;
        }
    return SPURDYN_OK;
}

spurdyn_status spurdyn_study_create(spurdyn_study **out)
{
    if (!out)
        return SPURDYN_ERR_INVALID_ARG;
    spurdyn_study *s = calloc(1, sizeof *s);
    if (!s)
        return SPURDYN_ERR_NOMEM;
    spurdyn_status st = set_default(s, SPURDYN_KEY_STUDY_CASE, "chaari");
    if (!st)
        st = apply_case(s, 0);
    if (st) {
        free(s);
        return st;
    }
    *out = s;
    return SPURDYN_OK;
}

void spurdyn_study_destroy(spurdyn_study *s)
{
    free(s);
}

spurdyn_status spurdyn_study_copy(const spurdyn_study *s, spurdyn_study **out)
{
    if (!s || !out)
        return SPURDYN_ERR_INVALID_ARG;
    *out = malloc(sizeof **out);
    if (!*out)
        return SPURDYN_ERR_NOMEM;
    **out = *s;
    return SPURDYN_OK;
}

void spurdyn_study_set_measured(spurdyn_study *s, const spurdyn_measured_profiles *m)
{
    if (s)
        s->measured = m;
}

void spurdyn_study_set_fe_stiffness(spurdyn_study *s, const spurdyn_fe_stiffness *f)
{
    if (s)
        s->fe = f;
}

static spurdyn_status unknown_key(const char *section, const char *name, int line,
                                  spurdyn_diagnostic *diag)
{
    char list[240] = "";
    size_t used = 0;
    bool section_known = false;
    for (int i = 0; i < SPURDYN_KEY_COUNT; i++) {
        const spurdyn_key_info *k = &spurdyn_key_table[i];
        if (strcmp(k->section, section))
            continue;
        section_known = true;
        if (used < sizeof list)
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", used ? ", " : "",
                                     k->name);
    }
    char key[64];
    snprintf(key, sizeof key, "%.30s.%.30s", section, name);
    static const char *const sections[] = {
        "study",  "gear",   "mesh",     "relief", "operation", "errors",      "system", "defect",
        "solver", "signal", "optimise", "sweep",  "tolerance", "bifurcation", NULL};
    char advice[200];
    spurdyn_status st;
    if (section_known) {
        if (spurdyn_study_key_advice(key, advice, sizeof advice) == SPURDYN_ADVICE_RENAMED)
            st = spurdyn_diagnostic_set(diag, SPURDYN_ERR_UNKNOWN_KEY, key, "%s", advice);
        else
            st = spurdyn_diagnostic_set(diag, SPURDYN_ERR_UNKNOWN_KEY, key,
                                        "unknown key '%.40s' in [%.40s]%s%s; its keys are %s", name,
                                        section, *advice ? ": " : "", advice, list);
    } else {
        spurdyn_study_word_advice(sections, section, advice, sizeof advice);
        st = spurdyn_diagnostic_set(diag, SPURDYN_ERR_UNKNOWN_KEY, key,
                                    "unknown section [%.40s]%s%s; the sections are study, gear, "
                                    "mesh, relief, operation, errors, system, defect, solver, "
                                    "signal, optimise, sweep, tolerance, bifurcation",
                                    section, *advice ? ": " : "", advice);
    }
    if (diag)
        diag->line = line;
    return st;
}

spurdyn_status spurdyn_study_set(spurdyn_study *s, const char *dotted, const char *value, int line,
                                 spurdyn_diagnostic *diag)
{
    if (!s || !dotted || !value)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_INVALID_ARG, "", "NULL argument");
    int i = spurdyn_study_key_find(dotted);
    if (i < 0) {
        const char *dot = strchr(dotted, '.');
        char section[64];
        if (!dot)
            return spurdyn_diagnostic_set(diag, SPURDYN_ERR_UNKNOWN_KEY, dotted,
                                          "'%.60s' is not of the form section.key", dotted);
        snprintf(section, sizeof section, "%.*s", (int)(dot - dotted), dotted);
        return unknown_key(section, dot + 1, line, diag);
    }
    study_value v;
    spurdyn_status st = parse_value(&spurdyn_key_table[i], value, line, &v, diag);
    if (st)
        return st;
    s->v[i] = v;
    s->is_explicit[i] = true;
    s->line[i] = line;
    if (i == SPURDYN_KEY_STUDY_CASE)
        return apply_case(s, v.choice);
    return SPURDYN_OK;
}

spurdyn_status spurdyn_study_assign(spurdyn_study *s, const char *assignment,
                                    spurdyn_diagnostic *diag)
{
    if (!assignment)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_INVALID_ARG, "", "NULL argument");
    const char *eq = strchr(assignment, '=');
    if (!eq || eq == assignment)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                      "override '%.60s' is not of the form section.key=value",
                                      assignment);
    char key[128], value[128];
    size_t kl = (size_t)(eq - assignment);
    if (kl >= sizeof key || strlen(eq + 1) >= sizeof value)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                      "override '%.60s...' is too long", assignment);
    memcpy(key, assignment, kl);
    key[kl] = '\0';
    snprintf(value, sizeof value, "%s", eq + 1);
    /* Trim white space around key and value. */
    char *k = key, *v = value;
    while (isspace((unsigned char)*k))
        k++;
    for (char *e = k + strlen(k); e > k && isspace((unsigned char)e[-1]);)
        *--e = '\0';
    while (isspace((unsigned char)*v))
        v++;
    for (char *e = v + strlen(v); e > v && isspace((unsigned char)e[-1]);)
        *--e = '\0';
    return spurdyn_study_set(s, k, v, 0, diag);
}

/* ---- parsing ---------------------------------------------------------- */

typedef struct parse_ctx {
    spurdyn_study *s;
    const char *text;
    size_t len, pos;
    int lineno;
    int entries; /* sections and keys seen */
    bool seen[SPURDYN_KEY_COUNT];
    spurdyn_status status;
    spurdyn_diagnostic *diag;
} parse_ctx;

static bool known_section(const char *name, size_t n)
{
    for (int i = 0; i < SPURDYN_KEY_COUNT; i++)
        if (strlen(spurdyn_key_table[i].section) == n &&
            !strncmp(spurdyn_key_table[i].section, name, n))
            return true;
    return false;
}

/* Hands inih one line at a time, with leading white space removed so that
 * indented lines are never read as continuation lines, and checks sections
 * (inih does not report a section that has no keys). */
static char *reader(char *str, int num, void *stream)
{
    parse_ctx *c = stream;
    if (c->status || c->pos >= c->len)
        return NULL;
    const char *start = c->text + c->pos;
    const char *nl = memchr(start, '\n', c->len - c->pos);
    size_t n = nl ? (size_t)(nl - start) + 1 : c->len - c->pos;
    c->pos += n;
    c->lineno++;
    while (n > 0 && (*start == ' ' || *start == '\t')) {
        start++;
        n--;
    }
    if ((int)n >= num)
        n = (size_t)num - 1; /* cannot happen: lines are checked before */
    memcpy(str, start, n);
    str[n] = '\0';
    if (str[0] == '[') {
        char *close = strchr(str, ']');
        if (!close) {
            c->status = spurdyn_diagnostic_set(c->diag, SPURDYN_ERR_PARSE, "",
                                               "section header '%.40s' has no closing ']'",
                                               strtok(str, "\r\n"));
            c->diag->line = c->lineno;
            return NULL;
        }
        if (!known_section(str + 1, (size_t)(close - str - 1))) {
            *close = '\0';
            c->status = unknown_key(str + 1, "", c->lineno, c->diag);
            return NULL;
        }
        c->entries++;
    } else if (str[0] && !strchr(";#\r\n", str[0]) && !strpbrk(str, "=:")) {
        c->status = spurdyn_diagnostic_set(c->diag, SPURDYN_ERR_PARSE, "",
                                           "expected a '[section]' line or a 'key = value' line");
        c->diag->line = c->lineno;
        return NULL;
    }
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *c = user;
    if (c->status)
        return 0;
    c->entries++;
    if (!*section) {
        c->status = spurdyn_diagnostic_set(c->diag, SPURDYN_ERR_PARSE, name,
                                           "key '%.60s' stands before any [section]", name);
        c->diag->line = c->lineno;
        return 0;
    }
    char dotted[128];
    snprintf(dotted, sizeof dotted, "%.60s.%.60s", section, name);
    int i = spurdyn_study_key_find(dotted);
    if (i >= 0 && c->seen[i]) {
        c->status = spurdyn_diagnostic_set(c->diag, SPURDYN_ERR_PARSE, dotted,
                                           "duplicate key '%s' (first set on line %d)", dotted,
                                           c->s->line[i]);
        c->diag->line = c->lineno;
        return 0;
    }
    c->status = spurdyn_study_set(c->s, dotted, value, c->lineno, c->diag);
    if (c->status)
        return 0;
    c->seen[i] = true;
    return 1;
}

spurdyn_status spurdyn_study_parse(spurdyn_study *s, const char *text, size_t len,
                                   spurdyn_diagnostic *diag)
{
    spurdyn_diagnostic local;
    if (!diag)
        diag = &local;
    spurdyn_diagnostic_clear(diag);
    if (!s || (!text && len))
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_INVALID_ARG, "", "NULL argument");
    /* Whole-text checks first: binary data and over-long lines. */
    int line = 1;
    size_t col = 0;
    for (size_t i = 0; i < len; i++) {
        if (text[i] == '\0') {
            diag->line = line;
            return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                          "the text has a NUL byte: this is binary data, not a "
                                          "study file");
        }
        if (text[i] == '\n') {
            line++;
            col = 0;
        } else if (++col > MAX_LINE) {
            diag->line = line;
            return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                          "line is longer than %d characters", MAX_LINE);
        }
    }
    /* a section header with more on its line ("[gear] z1 = 30"): the INI
     * reader would drop the rest silently */
    line = 1;
    for (size_t i = 0; i < len; line++) {
        size_t end = i;
        while (end < len && text[end] != '\n')
            end++;
        size_t a = i;
        while (a < end && (text[a] == ' ' || text[a] == '\t'))
            a++;
        if (a < end && text[a] == '[') {
            size_t b = a;
            while (b < end && text[b] != ']')
                b++;
            size_t c = b + 1;
            while (c < end && (text[c] == ' ' || text[c] == '\t' || text[c] == '\r'))
                c++;
            if (b < end && c < end && text[c] != ';' && text[c] != '#') {
                diag->line = line;
                return spurdyn_diagnostic_set(
                    diag, SPURDYN_ERR_PARSE, "",
                    "text after the section header %.*s: '%.*s' (put each key on a line of "
                    "its own)",
                    (int)(b + 1 - a > 40 ? 40 : b + 1 - a), text + a,
                    (int)(end - c > 60 ? 60 : end - c), text + c);
            }
        }
        i = end + 1;
    }
    spurdyn_study *work;
    spurdyn_status st = spurdyn_study_copy(s, &work);
    if (st)
        return st;
    parse_ctx c = {.s = work, .text = text, .len = len, .diag = diag};
    int r = ini_parse_stream(reader, &c, handler, &c);
    if (!c.status && r > 0) {
        diag->line = r;
        c.status = spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                          "expected a '[section]' line or a 'key = value' line");
    } else if (!c.status && r < 0) {
        c.status = SPURDYN_ERR_NOMEM;
    } else if (!c.status && c.entries == 0) {
        diag->line = 0;
        c.status = spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "",
                                          "the study is empty: it has no [section] and no "
                                          "'key = value' line");
    }
    if (!c.status)
        *s = *work;
    spurdyn_study_destroy(work);
    return c.status;
}

/* ---- queries and dump ------------------------------------------------- */

const char *spurdyn_study_value_text(const spurdyn_study *s, const char *dotted, char *buf,
                                     size_t size)
{
    int i = spurdyn_study_key_find(dotted);
    if (!s || i < 0 || !buf || !size)
        return NULL;
    value_text(&spurdyn_key_table[i], &s->v[i], buf, size);
    return buf;
}

double spurdyn_study_value(const spurdyn_study *s, const char *dotted)
{
    int i = spurdyn_study_key_find(dotted);
    if (!s || i < 0)
        return NAN;
    return s->v[i].num;
}

int spurdyn_study_key_line(const spurdyn_study *s, const char *dotted)
{
    int i = spurdyn_study_key_find(dotted);
    return (!s || i < 0) ? 0 : s->line[i];
}

spurdyn_status spurdyn_study_path(const spurdyn_study *s, const char *dotted, const char *folder,
                                  char *out, size_t size, spurdyn_diagnostic *diag)
{
    const int i = spurdyn_study_key_find(dotted);
    if (!s || i < 0 || !out || !size)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_INVALID_ARG, dotted ? dotted : "",
                                      "not a study key, or no room for the path");
    const char *name = s->v[i].text;
    int n;
    if (!strcmp(dotted, "mesh.fe_cache") && !strcmp(name, "user")) {
        const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
        if (xdg && xdg[0] == '/')
            n = snprintf(out, size, "%s/spurdyn/fe", xdg);
        else if (home && home[0])
            n = snprintf(out, size, "%s/.cache/spurdyn/fe", home);
        else
            return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, dotted,
                                          "user, but neither XDG_CACHE_HOME nor HOME is set: "
                                          "name a folder");
    } else if (name[0] != '/' && folder && folder[0] && s->line[i] > 0) {
        n = snprintf(out, size, "%s/%s", folder, name);
    } else {
        n = snprintf(out, size, "%s", name);
    }
    if (n < 0 || (size_t)n >= size)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, dotted, "the path is too long");
    return SPURDYN_OK;
}

typedef struct text_buf {
    char *data;
    size_t len, cap;
    bool failed;
} text_buf;

__attribute__((format(printf, 2, 3))) static void tb_printf(text_buf *b, const char *fmt, ...)
{
    if (b->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(b->data + b->len, b->cap - b->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            b->failed = true;
            return;
        }
        if ((size_t)n < b->cap - b->len) {
            b->len += (size_t)n;
            return;
        }
        size_t cap = 2 * b->cap + (size_t)n + 1;
        char *d = realloc(b->data, cap);
        if (!d) {
            b->failed = true;
            return;
        }
        b->data = d;
        b->cap = cap;
    }
}

char *spurdyn_study_dump(const spurdyn_study *s)
{
    if (!s)
        return NULL;
    text_buf b = {.data = malloc(4096), .cap = 4096};
    if (!b.data)
        return NULL;
    b.data[0] = '\0';
    tb_printf(&b, "# spurdyn %s study: every key with its value, unit and allowed values.\n",
              SPURDYN_VERSION_STRING);
    const char *section = "";
    for (int i = 0; i < SPURDYN_KEY_COUNT; i++) {
        const spurdyn_key_info *k = &spurdyn_key_table[i];
        if (strcmp(section, k->section)) {
            section = k->section;
            tb_printf(&b, "\n[%s]\n", section);
        }
        char range[200], val[SPURDYN_LIST_MAX + 1];
        format_range(k, range, sizeof range);
        value_text(k, &s->v[i], val, sizeof val);
        tb_printf(&b, "; %s (%s)\n%s = %s\n", k->doc, range, k->name, val);
    }
    if (b.failed) {
        free(b.data);
        return NULL;
    }
    return b.data;
}
