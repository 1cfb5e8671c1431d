// One actuator plugin described to MuJoCo: the mjpPlugin both plugins of the library (friction.c, servo.c)
// register themselves with, from register.c's library initialiser. Its own file so that the plugins depend
// on it and register.c on the plugins, with no file depending back on register.c.

#include "plugin.h"

int register_actuator_plugin(const char* name, int nattribute, const char* const* attributes,
                                    int (*nstate)(const mjModel*, int), int (*init)(const mjModel*, mjData*, int),
                                    void (*destroy)(mjData*, int),
                                    void (*reset)(const mjModel*, mjtNum*, void*, int),
                                    void (*compute)(const mjModel*, mjData*, int, int),
                                    void (*advance)(const mjModel*, mjData*, int)) {
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = name;
  plugin.capabilityflags |= mjPLUGIN_ACTUATOR;
  plugin.nattribute = nattribute;
  plugin.attributes = attributes;
  plugin.nstate = nstate;
  plugin.init = init;
  plugin.destroy = destroy;
  plugin.reset = reset;
  plugin.compute = compute;
  plugin.advance = advance;
  return mjp_registerPlugin(&plugin);
}
