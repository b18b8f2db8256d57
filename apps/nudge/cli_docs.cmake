# cmake -P script (target nudge_cli_docs): man pages and bash completion from the built
# program. -DNUDGE=<program> -DHELP2MAN=<help2man or empty> -DOUT=<folder> -DVERSION=<x.y.z>
#   OUT/man1/nudge.1.gz, OUT/man1/nudge-<command>.1.gz   (help2man, one per command)
#   OUT/completion/nudge                                  (nudge completion)
file(REMOVE_RECURSE ${OUT}/man1 ${OUT}/completion ${OUT}/wrappers)
file(MAKE_DIRECTORY ${OUT}/man1 ${OUT}/completion ${OUT}/wrappers)

function(run_checked)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

run_checked(${NUDGE} completion)
file(WRITE ${OUT}/completion/nudge "${run_out}")

if(HELP2MAN)
  # The commands and their one-line descriptions, from `nudge --help`.
  run_checked(${NUDGE} --help)
  string(REPLACE "\n" ";" lines "${run_out}")
  set(in_list OFF)
  set(commands "")
  foreach(line IN LISTS lines)
    if(line MATCHES "^Subcommands:")
      set(in_list ON)
    elseif(in_list AND line MATCHES "^  ([a-z][a-z0-9-]*)  +(.*)$")
      list(APPEND commands ${CMAKE_MATCH_1})
      set(desc_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
    elseif(in_list AND NOT line MATCHES "^ ")
      set(in_list OFF)
    endif()
  endforeach()
  if(NOT commands)
    message(FATAL_ERROR "no commands found in `nudge --help`:\n${run_out}")
  endif()

  set(see_also "")
  foreach(c IN LISTS commands)
    string(APPEND see_also ".BR nudge-${c} (1)\n")
  endforeach()
  file(WRITE ${OUT}/wrappers/nudge.h2m
       "[SEE ALSO]\n${see_also}\nEach command's page comes from `nudge <command> --help`.\n"
       "[REPORTING BUGS]\nSee CONTRIBUTING.md in the source tree.\n")
  file(WRITE ${OUT}/wrappers/command.h2m "[SEE ALSO]\n.BR nudge (1)\n")

  run_checked(${HELP2MAN} --no-info --section=1 --version-string=${VERSION}
              "--name=haptic shared-control robotic telemanipulation"
              --include=${OUT}/wrappers/nudge.h2m --output=${OUT}/man1/nudge.1 ${NUDGE})
  foreach(c IN LISTS commands)
    # help2man names a page after the program it runs: a wrapper called nudge-<command>.
    set(w ${OUT}/wrappers/nudge-${c})
    file(WRITE ${w} "#!/bin/sh\nexec '${NUDGE}' ${c} \"$@\"\n")
    file(CHMOD ${w} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
    run_checked(${HELP2MAN} --no-info --section=1 --version-string=${VERSION} "--name=${desc_${c}}"
                --include=${OUT}/wrappers/command.h2m --output=${OUT}/man1/nudge-${c}.1 ${w})
  endforeach()
  find_program(GZIP gzip)
  if(GZIP)
    file(GLOB pages ${OUT}/man1/*.1)
    run_checked(${GZIP} -9 -n -f ${pages})
  endif()
endif()
file(REMOVE_RECURSE ${OUT}/wrappers)
file(TOUCH ${OUT}/stamp)
