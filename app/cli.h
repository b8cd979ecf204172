// The penumbra command line as a library function: app/main.cpp calls it, and tests/app/test_cli.cpp
// drives it in-process (flags, messages, exit codes) without spawning the program.
#pragma once

namespace penumbra::app {

// Parses argv (subcommands render, bench, stress, info) and runs the subcommand. Prints to
// standard output and standard error as the program does; returns the process exit code:
//   0    success (and --help)
//   1    the run failed: a bad or missing scene file, an unwritable output, a refused
//        combination of options, a failed check; stderr: "penumbra: error: MESSAGE"
//   2    a value refused after parsing (CLI::ValidationError, e.g. --light-size 0x1);
//        stderr: "penumbra: error: OPTION: problem"
//   CLI11's own code for a parse error (unknown flag 109, a value failing its check 105, a
//        missing required argument 106, ...), with CLI11's message on stderr
int run_cli(int argc, char** argv);

}  // namespace penumbra::app
