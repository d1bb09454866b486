/* Study files: one test per validation rule, overrides, cases, dump. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/study.h"
#include "tap.h"

static spurdyn_status parse(const char *text, spurdyn_diagnostic *d)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    spurdyn_status st = spurdyn_study_parse(s, text, strlen(text), d);
    spurdyn_study_destroy(s);
    return st;
}

static void rejects(const char *what, const char *text, spurdyn_status want, int line,
                    const char *key, const char *fragment)
{
    spurdyn_diagnostic d;
    spurdyn_status st = parse(text, &d);
    ok(st == want && d.line == line && (!key || !strcmp(d.key, key)) &&
           (!fragment || strstr(d.message, fragment)),
       "%s: status %s line %d key '%s': %s", what, spurdyn_status_name(st), d.line, d.key,
       d.message);
}

static void rules(void)
{
    spurdyn_diagnostic d;
    ok(parse("[gear]\nz1 = 21\n", &d) == SPURDYN_OK, "a valid study parses");
    rejects("unknown section", "[gear]\nz1 = 20\n[gaer]\nz2 = 3\n", SPURDYN_ERR_UNKNOWN_KEY, 3,
            NULL, "unknown section [gaer]");
    rejects("unknown section without keys", "[gear]\nz1 = 20\n[nothing]\n", SPURDYN_ERR_UNKNOWN_KEY,
            3, NULL, "unknown section");
    rejects("unknown key", "[gear]\n\nmodule = 3\n", SPURDYN_ERR_UNKNOWN_KEY, 3, "gear.module",
            "module_mm");
    rejects("duplicate key", "[gear]\nz1 = 20\n; comment\nz1 = 21\n", SPURDYN_ERR_PARSE, 4,
            "gear.z1", "first set on line 2");
    rejects("non-numeric value", "[gear]\nmodule_mm = three\n", SPURDYN_ERR_RANGE, 2,
            "gear.module_mm", "[0.1, 100] mm");
    rejects("trailing garbage", "[gear]\nmodule_mm = 3mm\n", SPURDYN_ERR_RANGE, 2, "gear.module_mm",
            "not a number");
    rejects("NaN", "[operation]\ntorque_Nm = nan\n", SPURDYN_ERR_RANGE, 2, "operation.torque_Nm",
            "not finite");
    rejects("infinity", "[operation]\nspeed_rpm = inf\n", SPURDYN_ERR_RANGE, 2,
            "operation.speed_rpm", "not finite");
    rejects("out of range (negative teeth)", "[gear]\nz1 = -20\n", SPURDYN_ERR_RANGE, 2, "gear.z1",
            "whole number in [5, 1000]");
    rejects("zero module", "[gear]\nmodule_mm = 0\n", SPURDYN_ERR_RANGE, 2, "gear.module_mm",
            "out of range");
    rejects("zero face width", "[gear]\nface_width_mm = 0\n", SPURDYN_ERR_RANGE, 2,
            "gear.face_width_mm", NULL);
    rejects("negative mass", "[system]\nmass_pinion_kg = -1\n", SPURDYN_ERR_RANGE, 2,
            "system.mass_pinion_kg", NULL);
    rejects("zero stiffness", "[system]\nbearing_stiffness1_N_per_m = 0\n", SPURDYN_ERR_RANGE, 2,
            "system.bearing_stiffness1_N_per_m", NULL);
    rejects("zero inertia", "[system]\ninertia_load_kg_m2 = 0\n", SPURDYN_ERR_RANGE, 2,
            "system.inertia_load_kg_m2", NULL);
    rejects("negative tolerance", "[errors]\nprofile_um = -2\n", SPURDYN_ERR_RANGE, 2,
            "errors.profile_um", NULL);
    rejects("fractional teeth", "[gear]\nz2 = 40.5\n", SPURDYN_ERR_RANGE, 2, "gear.z2",
            "not a whole number");
    rejects("unknown word", "[relief]\ntype = crown\n", SPURDYN_ERR_RANGE, 2, "relief.type",
            "none, tip, root, tip+root");
    rejects("bad length word", "[relief]\nlength_mm = medium\n", SPURDYN_ERR_RANGE, 2,
            "relief.length_mm", "long, short");
    rejects("not key = value", "[gear]\nz1 20\n", SPURDYN_ERR_PARSE, 2, NULL, "key = value");
    rejects("unclosed section", "[gear\nz1 = 20\n", SPURDYN_ERR_PARSE, 1, NULL, NULL);
    rejects("key before any section", "z1 = 20\n", SPURDYN_ERR_PARSE, 1, NULL, "before any");
    rejects("empty text", "", SPURDYN_ERR_PARSE, 0, NULL, "empty");
    rejects("only comments", "; nothing\n# here\n\n", SPURDYN_ERR_PARSE, 0, NULL, "empty");
    char longline[300];
    memset(longline, 'a', sizeof longline);
    memcpy(longline, "[gear]\nz1 = 20 ;", 16);
    longline[299] = '\0';
    rejects("over-long line", longline, SPURDYN_ERR_PARSE, 2, NULL, "longer than");
    rejects("bad study name", "[study]\nname = a/b\n", SPURDYN_ERR_RANGE, 2, "study.name", NULL);

    /* The NUL-byte case needs an explicit length. */
    spurdyn_study *s;
    spurdyn_study_create(&s);
    const char bin[] = "[gear]\nz1 = 2\0\x01";
    ok(spurdyn_study_parse(s, bin, sizeof bin - 1, &d) == SPURDYN_ERR_PARSE && d.line == 2 &&
           strstr(d.message, "NUL"),
       "a NUL byte is binary data (line %d: %s)", d.line, d.message);
    spurdyn_study_destroy(s);
}

static void behaviour(void)
{
    spurdyn_study *s;
    spurdyn_diagnostic d;
    spurdyn_study_create(&s);
    const char *text = "  [gear]  \n   z1 = 25   ; inline comment\n\tmodule_mm=2.5\n";
    ok(spurdyn_study_parse(s, text, strlen(text), &d) == SPURDYN_OK,
       "indented lines and inline comments are fine (%s)", d.message);
    ok(spurdyn_study_value(s, "gear.z1") == 25 && spurdyn_study_value(s, "gear.module_mm") == 2.5,
       "values read back");
    ok(spurdyn_study_key_line(s, "gear.module_mm") == 3, "the line of each key is recorded");
    /* A failed parse leaves the study unchanged. */
    const char *bad = "[gear]\nz1 = 30\nz2 = oops\n";
    spurdyn_study_parse(s, bad, strlen(bad), &d);
    ok(spurdyn_study_value(s, "gear.z1") == 25, "a failed parse changes nothing");
    /* Overrides. */
    ok(spurdyn_study_assign(s, "gear.x1 = 0.25", &d) == SPURDYN_OK &&
           spurdyn_study_value(s, "gear.x1") == 0.25,
       "--set gear.x1=0.25");
    ok(spurdyn_study_assign(s, "gear.x1", &d) == SPURDYN_ERR_PARSE, "--set without '=' (%s)",
       d.message);
    ok(spurdyn_study_assign(s, "gear.bogus=1", &d) == SPURDYN_ERR_UNKNOWN_KEY,
       "--set of an unknown key (%s)", d.message);
    ok(spurdyn_study_assign(s, "x1=1", &d) == SPURDYN_ERR_UNKNOWN_KEY, "--set without a section");
    /* Resolve converts to SI. */
    spurdyn_study_config cfg;
    ok(spurdyn_study_resolve(s, &cfg, &d) == SPURDYN_OK, "resolve");
    const spurdyn_case *c = &cfg.base;
    is_rel(c->gear.module, 2.5e-3, 1e-15, "module_mm 2.5 -> 0.0025 m");
    is_rel(c->speed, 1500 * 2 * M_PI / 60, 1e-15, "speed_rpm 1500 -> rad/s");
    is_rel(c->system.backlash, 100e-6, 1e-15, "backlash_um 100 -> m");
    ok(c->relief.extent == SPURDYN_RELIEF_LONG, "relief length defaults to long");
    spurdyn_study_destroy(s);

    /* Cases: study.case loads case B wherever a key was not set, in any order. */
    spurdyn_study_create(&s);
    const char *b = "[gear]\nface_width_mm = 30\n[study]\ncase = dias\n";
    ok(spurdyn_study_parse(s, b, strlen(b), &d) == SPURDYN_OK, "case dias parses");
    ok(spurdyn_study_value(s, "gear.z1") == 27 && spurdyn_study_value(s, "gear.z2") == 35 &&
           spurdyn_study_value(s, "gear.face_width_mm") == 30,
       "case B teeth 27/35 are loaded; the explicit face width 30 mm survives");
    spurdyn_study_resolve(s, &cfg, &d);
    is_rel(c->torque * 2000 * 2 * M_PI / 60, 80e3, 1e-12, "case B: 80 kW at 2000 rpm");
    spurdyn_study_destroy(s);

    /* Dump reproduces itself. */
    spurdyn_study_create(&s);
    spurdyn_study_assign(s, "study.case=dias", &d);
    spurdyn_study_assign(s, "relief.type=tip+root", &d);
    spurdyn_study_assign(s, "relief.length_mm=1.7", &d);
    spurdyn_study_assign(s, "system.inertia_motor_kg_m2=0.1234567890123", &d);
    char *one = spurdyn_study_dump(s);
    spurdyn_study *s2;
    spurdyn_study_create(&s2);
    spurdyn_status st = spurdyn_study_parse(s2, one, strlen(one), &d);
    char *two = spurdyn_study_dump(s2);
    ok(st == SPURDYN_OK && !strcmp(one, two), "dump -> parse -> dump gives the same text (%s)",
       st ? d.message : "ok");
    ok(spurdyn_study_value(s2, "system.inertia_motor_kg_m2") == 0.1234567890123,
       "numbers survive the dump exactly");
    free(one);
    free(two);
    spurdyn_study_destroy(s);
    spurdyn_study_destroy(s2);
    ok(spurdyn_study_key_count() > 40 && spurdyn_study_key_find("relief.amount_um") >= 0 &&
           spurdyn_study_key_find("gear.nonesuch") < 0,
       "the key table knows the documented interface keys");
    static const char *required[] = {"gear.z1",
                                     "gear.z2",
                                     "gear.module_mm",
                                     "gear.pressure_angle_deg",
                                     "gear.face_width_mm",
                                     "gear.x1",
                                     "gear.x2",
                                     "relief.type",
                                     "relief.shape",
                                     "relief.amount_um",
                                     "relief.length_mm",
                                     "operation.speed_rpm",
                                     "operation.torque_Nm",
                                     "errors.profile_um",
                                     "errors.variation",
                                     "errors.seed",
                                     "errors.eccentricity1_um",
                                     "errors.eccentricity2_um",
                                     "system.backlash_um"};
    int missing = 0;
    for (size_t i = 0; i < sizeof required / sizeof *required; i++)
        missing += spurdyn_study_key_find(required[i]) < 0;
    ok(missing == 0, "every documented interface key exists (%d missing)", missing);
}

/* A name one or two keystrokes from a key gets that key as a suggestion; a
 * renamed key names its new name; a name far from every key gets none. */
static void advice(void)
{
    char buf[200];
    struct {
        const char *typed, *want;
    } slips[] = {
        {"gear.modul_mm", "did you mean gear.module_mm?"},      /* dropped letter */
        {"gear.mdoule_mm", "did you mean gear.module_mm?"},     /* swapped letters */
        {"Gear.Module_MM", "did you mean gear.module_mm?"},     /* case */
        {"relief.amount_mm", "did you mean relief.amount_um?"}, /* unit slip */
        {"operation.torque_kNm", "did you mean operation.torque_Nm?"},
        {"gear.bore1_mm", "gear.bore1_mm is now gear.bore_radius1_mm"},
        {"optimise.robust", "optimise.robust is now optimise.draw_statistic"},
    };
    for (size_t i = 0; i < sizeof slips / sizeof *slips; i++) {
        spurdyn_study_key_advice(slips[i].typed, buf, sizeof buf);
        ok(!strncmp(buf, slips[i].want, strlen(slips[i].want)), "advice for %s: '%s'",
           slips[i].typed, buf);
    }
    ok(spurdyn_study_key_advice("gear.banana", buf, sizeof buf) == SPURDYN_ADVICE_NONE && !*buf,
       "no advice for a name far from every key ('%s')", buf);
    ok(spurdyn_study_key_advice("gear.bore2_mm", buf, sizeof buf) == SPURDYN_ADVICE_RENAMED,
       "a renamed key is reported as renamed");
    const char *const words[] = {"linear", "parabolic", NULL};
    ok(!strcmp(spurdyn_study_word_advice(words, "parabolc", buf, sizeof buf),
               "did you mean parabolic?"),
       "a word one letter off gets a suggestion ('%s')", buf);
    ok(!*spurdyn_study_word_advice(words, "crown", buf, sizeof buf), "a far word gets none");

    /* the same advice in the parser's messages, with the line */
    rejects("unknown key with a slip", "[gear]\nz1 = 20\nmodul_mm = 3\n", SPURDYN_ERR_UNKNOWN_KEY,
            3, "gear.modul_mm", "did you mean gear.module_mm?");
    rejects("unknown section with a slip", "[gears]\nz1 = 20\n", SPURDYN_ERR_UNKNOWN_KEY, 1, NULL,
            "did you mean gear?");
    rejects("renamed bore key", "[gear]\nbore1_mm = 12\n", SPURDYN_ERR_UNKNOWN_KEY, 2,
            "gear.bore1_mm", "is now gear.bore_radius1_mm");
    rejects("word with a slip", "[relief]\nshape = parabolc\n", SPURDYN_ERR_RANGE, 2,
            "relief.shape", "did you mean parabolic?");
}

/* The modules below the study name parameters (a key without its unit
 * suffix); the study maps each back to its key, one to one, and locates it. */
static void parameter_names(void)
{
    int own = 0, shortened = 0, clash = 0;
    for (int i = 0; i < spurdyn_study_key_count(); i++) {
        const spurdyn_key_info *k = spurdyn_study_key(i);
        char key[96];
        snprintf(key, sizeof key, "%s.%s", k->section, k->name);
        own += spurdyn_study_key_of_field(key) == i;
        /* a shorter name (the key cut at an underscore) that stands for it */
        for (char *u = strrchr(key, '_'); u; *u = '\0', u = strrchr(key, '_')) {
            *u = '\0';
            if (spurdyn_study_key_of_field(key) == i) {
                shortened++;
                clash += spurdyn_study_key_find(key) >= 0; /* the name of another key */
            }
            *u = '_';
        }
    }
    ok(own + shortened == spurdyn_study_key_count() && shortened > 0 && clash == 0,
       "every key has one parameter name: itself (%d) or without its unit suffix (%d), none "
       "another key's (%d clashes)",
       own, shortened, clash);
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_diagnostic_set(&d, SPURDYN_ERR_GEOMETRY, "gear.bore_radius1,gear.module,gear.x1", "m");
    spurdyn_study_name_keys(NULL, &d);
    ok(!strcmp(d.key, "gear.bore_radius1_mm,gear.module_mm,gear.x1"),
       "a list of parameters names its keys: %s", d.key);
    spurdyn_study *s;
    spurdyn_study_create(&s);
    const char *text = "[study]\nname = t\n[defect]\nface_width_mm = 2\n";
    spurdyn_study_parse(s, text, strlen(text), NULL);
    spurdyn_diagnostic_clear(&d);
    spurdyn_diagnostic_set(&d, SPURDYN_ERR_RANGE, "defect.face_width", "m");
    spurdyn_study_name_keys(s, &d);
    ok(!strcmp(d.key, "defect.face_width_mm") && d.line == 4,
       "a parameter's diagnostic is located at its key's line (%s, line %d)", d.key, d.line);
    spurdyn_diagnostic_set(&d, SPURDYN_ERR_RANGE, "relief.amount_um,not.a_key", "m");
    spurdyn_study_name_keys(NULL, &d);
    ok(!strcmp(d.key, "relief.amount_um,not.a_key"),
       "keys and unknown names are kept as they are (%s)", d.key);
    spurdyn_study_destroy(s);
}

/* Path keys: the study file's own relative paths start at its folder; a
 * default, an override or an absolute path is as written. */
static void paths(void)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    const char *text = "[errors]\nmeasured_file = m.csv\n[mesh]\nfe_cache = cache\n";
    spurdyn_diagnostic d;
    spurdyn_study_parse(s, text, strlen(text), &d);
    char out[256];
    ok(!spurdyn_study_path(s, "errors.measured_file", "studies", out, sizeof out, &d) &&
           !strcmp(out, "studies/m.csv"),
       "a relative path the study file names starts at its folder: %s", out);
    ok(!spurdyn_study_path(s, "errors.measured_file", NULL, out, sizeof out, &d) &&
           !strcmp(out, "m.csv"),
       "without a folder it is as written: %s", out);
    spurdyn_study_set(s, "mesh.fe_cache", "elsewhere", 0, &d);
    ok(!spurdyn_study_path(s, "mesh.fe_cache", "studies", out, sizeof out, &d) &&
           !strcmp(out, "elsewhere"),
       "an override is as written (the working folder's): %s", out);
    const char *abs = "[mesh]\nfe_cache = /abs\n";
    spurdyn_study_parse(s, abs, strlen(abs), &d);
    ok(!spurdyn_study_path(s, "mesh.fe_cache", "studies", out, sizeof out, &d) &&
           !strcmp(out, "/abs"),
       "an absolute path is as written: %s", out);
    spurdyn_study_set(s, "mesh.fe_cache", "user", 0, &d);
    setenv("XDG_CACHE_HOME", "/x/cache", 1);
    ok(!spurdyn_study_path(s, "mesh.fe_cache", "studies", out, sizeof out, &d) &&
           !strcmp(out, "/x/cache/spurdyn/fe"),
       "mesh.fe_cache = user is the user's cache folder: %s", out);
    char tiny[8];
    ok(spurdyn_study_path(s, "mesh.fe_cache", NULL, tiny, sizeof tiny, &d) == SPURDYN_ERR_RANGE &&
           !strcmp(d.key, "mesh.fe_cache"),
       "a path that does not fit is refused: %s", d.message);
    spurdyn_study_destroy(s);
}

int main(void)
{
    rules();
    paths();
    behaviour();
    advice();
    parameter_names();
    return done_testing();
}
