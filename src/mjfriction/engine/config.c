// The one configuration parser and the plugin's messages (plugin.h).

#include "plugin.h"

// --------------------------------------------------------------------------------------------------------
// Messages, each once. A configuration the plugin refuses fails its `init` with MuJoCo's error (mju_error: the
// compiler's or mj_makeData's one message, naming the key; a warning before a failed init would be repeated by
// MuJoCo's "plugin->init failed" message). An edit at run time that cannot be honoured is refused with MuJoCo's
// warning (mju_warning) the first time the data meets it.

_Thread_local char REASON[1024];

void say(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  vsnprintf(REASON, sizeof(REASON), fmt, args);
  va_end(args);
}

// a run-time warning, the first time *seen lacks `bit`
void warn_once(int* seen, int bit, const char* fmt, ...) {
  if (*seen & bit) return;
  *seen |= bit;
  char text[1024];
  va_list args;
  va_start(args, fmt);
  vsnprintf(text, sizeof(text), fmt, args);
  va_end(args);
  mju_warning("%s", text);
}


// --------------------------------------------------------------------------------------------------------
// The one configuration parser: a key's text read against its declaration (generated/params.h)

// 0 and the value in *out; -1 after a message naming the key. `who` names the plugin and instance.
int parse_value(const mjModel* m, int instance, const char* who, const ParamSpec* ps, int required,
                       double* out) {
  const char* text = mj_getPluginConfig(m, instance, ps->name);
  if (!text || !text[0]) {
    if (required) {
      say("%s: key '%s': expected a value", who, ps->name);
      return -1;
    }
    *out = 0.0;
    return 0;
  }
  if (ps->kind == 1) {
    if (!strcmp(text, "true") || !strcmp(text, "1")) {
      *out = 1.0;
      return 0;
    }
    if (!strcmp(text, "false") || !strcmp(text, "0")) {
      *out = 0.0;
      return 0;
    }
    say("%s: key '%s': expected true or false (got '%s')", who, ps->name, text);
    return -1;
  }
  if (ps->kind == 2) {
    const char* c = ps->choices;
    for (int index = 0; *c; index++) {
      const char* bar = strchr(c, '|');
      size_t n = bar ? (size_t)(bar - c) : strlen(c);
      if (strlen(text) == n && !strncmp(text, c, n)) {
        *out = index;
        return 0;
      }
      c += n + (bar ? 1 : 0);
    }
    say("%s: key '%s': expected one of %s (got '%s')", who, ps->name, ps->choices, text);
    return -1;
  }
  char* end = NULL;
  double x = strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (!end || *end || !isfinite(x)) {
    say("%s: key '%s': expected a finite number (got '%s')", who, ps->name, text);
    return -1;
  }
  // the Python parameters' ranges (mjfriction.params._check_range), a positive value a normal double
  if (ps->has_min && (x < ps->min || (ps->exclusive_min && x == ps->min))) {
    say("%s: key '%s': expected a value %s %g (got %s)", who, ps->name, ps->exclusive_min ? ">" : ">=", ps->min,
        text);
    return -1;
  }
  if (ps->has_min && ps->exclusive_min && ps->min == 0.0 && x < DBL_MIN) {  // a subnormal: 1/x overflows
    say("%s: key '%s': expected a value > 0 that is a normal double (>= %g) (got %s)", who, ps->name, DBL_MIN,
        text);
    return -1;
  }
  if (ps->has_max && x > ps->max) {
    say("%s: key '%s': expected a value <= %g (got %s)", who, ps->name, ps->max, text);
    return -1;
  }
  *out = x;
  return 0;
}

