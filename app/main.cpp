// penumbra: the command line. `penumbra render` draws a scene to a PNG; `penumbra info` describes
// a scene's meshes (triangles, welding, bounds, edges, closedness). The subcommands live in
// app/cli.cpp (app::run_cli), so the tests drive them in-process.
#include "app/cli.h"

int main(int argc, char** argv) { return penumbra::app::run_cli(argc, argv); }
