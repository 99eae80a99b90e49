// fhc-tune: everything lives in lib/commands (commands.h); this main only calls its command.
#include "fhc/commands/commands.h"

int main(int argc, char** argv) {
  return fhc::commands::Main("fhc-tune", fhc::commands::RunTune, argc, argv);
}
