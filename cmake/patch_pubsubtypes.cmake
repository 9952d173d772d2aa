# Patches fastddsgen 2.3's <idl>PubSubTypes.cxx so that a malformed payload is refused, not thrown.
#
# The generated serialize()/deserialize() catch only fastcdr's NotEnoughMemoryException; a payload
# with a bad encapsulation byte or a boolean that is neither 0 nor 1 throws BadParamException, which
# Fast DDS does not catch on take(): one sample from any participant ended the reading process in
# std::terminate (found by tests/fuzz, target wire). The catch clauses now take fastcdr's base
# exception, so such a sample is refused (deserialize returns false) like a short one.
#
# Usage: cmake -DFILE=<out>/skeinPubSubTypes.cxx -P patch_pubsubtypes.cmake
if(NOT FILE)
  message(FATAL_ERROR "patch_pubsubtypes.cmake: pass -DFILE=<generated skeinPubSubTypes.cxx>")
endif()
file(READ "${FILE}" text)
set(narrow "catch (eprosima::fastcdr::exception::NotEnoughMemoryException& /*exception*/)")
string(FIND "${text}" "${narrow}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "patch_pubsubtypes.cmake: no '${narrow}' in ${FILE}; "
                      "the fastddsgen output changed, update this script")
endif()
string(REPLACE "${narrow}" "catch (eprosima::fastcdr::exception::Exception& /*exception*/)" text
  "${text}")
file(WRITE "${FILE}" "${text}")
