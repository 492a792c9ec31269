# fastddsgen 2.3 with -typeobject makes the constructor of every generated type call
# registerparasimTypes(), which walks Fast DDS' type-object registry each time: in a server that
# builds samples at kHz rates it was most of the CPU (measured: 60 % at 100 sessions, and twice the
# lockstep round trip). The type objects only need registering once, before topics and content
# filters are created: transport::AddParasimTopics does that (std::call_once). This script, run on
# the generated parasim.cxx at build time, removes the calls from the constructors.
file(READ "${FILE}" text)
string(REPLACE "    registerparasimTypes();\n"
               "    // registerparasimTypes(): once, in transport::AddParasimTopics\n" text "${text}")
file(WRITE "${FILE}" "${text}")
