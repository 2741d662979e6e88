// baustelle: the command-line front end. Thin: parses options, calls the modules, maps errors
// to exit codes (0 ok, 1 the answer is "no" / a check failed, 2 bad input or usage).
#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  CLI::App app{"Baustelle: plans how robots build a building"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
