# Patches fastddsgen 2.3's -typeobject output so that registerskeinTypes() does its work once.
#
# The generated constructor of every IDL struct calls registerskeinTypes(), which re-adds every
# type object to Fast DDS's TypeObjectFactory (tens of microseconds), so each sample a reader
# takes or a writer builds paid for it. The generated function is renamed and wrapped in
# std::call_once; what it registers, and that it runs before the first participant is created
# (RegisterTypesOnce in common/src/dds/participant.cc), is unchanged.
#
# Usage: cmake -DFILE=<out>/skeinTypeObject.cxx -P patch_typeobject.cmake
if(NOT FILE)
  message(FATAL_ERROR "patch_typeobject.cmake: pass -DFILE=<generated skeinTypeObject.cxx>")
endif()
file(READ "${FILE}" text)
string(FIND "${text}" "void registerskeinTypes()\n" at)
if(at EQUAL -1)
  message(FATAL_ERROR "patch_typeobject.cmake: no 'void registerskeinTypes()' in ${FILE}; "
                      "the fastddsgen output changed, update this script")
endif()
string(REPLACE "void registerskeinTypes()\n" "static void registerskeinTypesOnce()\n" text "${text}")
string(APPEND text "
// Added by cmake/patch_typeobject.cmake: register the type objects once per process.
#include <mutex>
void registerskeinTypes()
{
    static std::once_flag once;
    std::call_once(once, registerskeinTypesOnce);
}
")
file(WRITE "${FILE}" "${text}")
