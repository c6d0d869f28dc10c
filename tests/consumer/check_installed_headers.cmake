# Installs the built library into a scratch prefix, then compiles each installed header on its
# own (-fsyntax-only) with the prefix's include folders and the dependencies' (Eigen, Ceres) as
# the only search paths: a header that includes one that was not installed, or that is not
# self-contained, fails. Invoked by CTest with -DBUILD_DIR, -DWORK_DIR, -DCXX and -DINCLUDE_DIRS
# (the dependencies' include folders, separated by |).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed (${rc})")
endif()
set(include_root ${WORK_DIR}/prefix/include)
file(GLOB_RECURSE headers RELATIVE ${include_root} ${include_root}/*.h)
list(LENGTH headers count)
if(NOT EXISTS ${include_root}/switchdyn/switchdyn.h)
  message(FATAL_ERROR "the umbrella header switchdyn/switchdyn.h was not installed")
endif()
set(flags -std=c++17 -fsyntax-only -I${include_root} -I${include_root}/switchdyn)
string(REPLACE "|" ";" dependency_dirs "${INCLUDE_DIRS}")
foreach(dir ${dependency_dirs})
  if(dir)
    list(APPEND flags -I${dir})  # a system folder (/usr/include) given here is ignored
  endif()
endforeach()
set(failed "")
foreach(header ${headers})
  execute_process(COMMAND ${CXX} ${flags} -x c++ ${include_root}/${header}
                  RESULT_VARIABLE rc ERROR_VARIABLE errors OUTPUT_QUIET)
  if(rc)
    string(REGEX MATCH "[^\n]*error[^\n]*" first_error "${errors}")
    message(STATUS "${header}: ${first_error}")
    list(APPEND failed ${header})
  endif()
endforeach()
if(failed)
  list(LENGTH failed failed_count)
  message(FATAL_ERROR "${failed_count} of ${count} installed headers do not compile alone: ${failed}")
endif()
message(STATUS "${count} installed headers, each compiles alone against the installed copy")
