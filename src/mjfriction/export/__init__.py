"""What the testbed writes for other MuJoCo programs: a scenario's model (:mod:`.scenario`, ``mjfriction export
SCENARIO``), identified servos on a whole robot (:mod:`.robot`, ``mjfriction export --params ... --joint ...``)
and the engine plugin's parameter tables, ``engine/generated/params.h`` (:mod:`.plugin_tables`).

It sits above the run and the identification on purpose: an export reads a scenario (:mod:`mjfriction.run.scenario`)
or an identification's ``params.json`` (:mod:`mjfriction.identification.model`) and writes plugin elements with
:mod:`mjfriction.engine.export`; nothing below it imports it (docs/architecture.md, the layer table)."""
