// hexdual: command-line entry point (tools/cli/dispatch.cpp does the work).
#include "cli.hpp"

int main(int argc, char** argv) { return hexdual::cli::dispatch(argc, argv); }
