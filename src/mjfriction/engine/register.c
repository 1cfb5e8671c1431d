// What MuJoCo and the Python side see: the two actuator plugins registered when the library is loaded
// (mj_loadPluginLibrary, or mjfriction.load_plugin()), and the law table for mjfriction.engine (plugin.h).

#include "plugin.h"

// --------------------------------------------------------------------------------------------------------
// Introspection for the Python side (mjfriction.engine): the laws' table and the kernels themselves

MJF_API int mjfriction_law_count(void) { return NLAWS; }

MJF_API const char* mjfriction_law_name(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].name : NULL; }

MJF_API int mjfriction_law_code(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].code : -1; }

MJF_API int mjfriction_law_nstate(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].nstate : -1; }

MJF_API int mjfriction_law_nparam(int q) { return (q >= 0 && q < NLAWS) ? LAWS[q].nparam : -1; }

MJF_API const char* mjfriction_law_param(int q, int j) {
  return (q >= 0 && q < NLAWS && j >= 0 && j < LAWS[q].nparam) ? LAWS[q].params[j].name : NULL;
}

MJF_API int mjfriction_servo_count(void) { return NSERVO; }

MJF_API const char* mjfriction_servo_key(int k) { return (k >= 0 && k < NSERVO) ? SERVO_TABLE[k].spec.name : NULL; }

MJF_API int mjfriction_law_width(void) { return NPARAM; }

// --------------------------------------------------------------------------------------------------------
// Registration: each plugin registers itself (friction.c, servo.c, through actuator.c)

mjPLUGIN_LIB_INIT(mjfriction) {
  friction_register();
  servo_register();
}
