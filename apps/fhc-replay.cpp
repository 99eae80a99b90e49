// fhc-replay: everything lives in lib/commands (commands.h); this main only calls its command.
#include "fhc/commands/commands.h"

int main(int argc, char** argv) {
  return fhc::commands::Main("fhc-replay", fhc::commands::RunReplay, argc, argv);
}
