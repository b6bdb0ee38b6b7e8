// cfid: contact formation identification from force/torque readings.
//
// Exit status: 0 on success, 2 on any bad input or usage (with one line `cfid: error: ...` on
// stderr), 3 on an internal error (a bug; please report it).

#include "run.hpp"

int main(int argc, char** argv) { return cfid::app::Run(argc, argv); }
