# sideslip-dbcgen with OUTPUT the input DBC (here through a second name, a symlink) is refused,
# exit 2, and the DBC is left as it was; a good run leaves no temporary beside its output.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(COPY "${SOURCE}" DESTINATION "${WORK}")
get_filename_component(_name "${SOURCE}" NAME)
set(_dbc "${WORK}/${_name}")
file(CREATE_LINK "${_dbc}" "${WORK}/alias.hpp" SYMBOLIC)
file(SHA256 "${_dbc}" _before)
execute_process(COMMAND "${DBCGEN}" "${_dbc}" "${WORK}/alias.hpp"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
file(SHA256 "${_dbc}" _after)
if(NOT rc EQUAL 2 OR NOT err MATCHES "alias.hpp is the input DBC as well: nothing written"
   OR NOT _before STREQUAL _after)
  message(FATAL_ERROR "dbcgen onto its input: rc=${rc} err=${err}")
endif()
execute_process(COMMAND "${DBCGEN}" "${_dbc}" "${WORK}/out.hpp" RESULT_VARIABLE rc
                ERROR_VARIABLE err)
file(GLOB _left "${WORK}/*dbcgen-tmp*")
if(NOT rc EQUAL 0 OR NOT EXISTS "${WORK}/out.hpp" OR _left)
  message(FATAL_ERROR "dbcgen good run: rc=${rc} err=${err} left=${_left}")
endif()
