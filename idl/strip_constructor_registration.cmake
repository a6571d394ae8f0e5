# Run after fastddsgen -typeobject on <name>.cxx (FILE, NAME given with -D). fastddsgen 2.3 makes
# every message's default constructor call register<NAME>Types(), which re-adds every type
# object of the file to Fast DDS's factory on each construction: 0.65 ms for a
# JointTorqueCommandMsg and 8.9 ms for a PlantStatusMsg on the 2-core VM. The runtime registers
# them once per process instead (coop::msg::registerTypeObjects(), before its first participant), so
# the constructors lose the call.
file(READ "${FILE}" text)
string(REGEX REPLACE "\n([ \t]*)register${NAME}Types\\(\\);"
       "\n\\1// type objects: coop::msg::registerTypeObjects(), once per process" text "${text}")
file(WRITE "${FILE}" "${text}")
