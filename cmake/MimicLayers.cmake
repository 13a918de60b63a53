# mimic_discover_layers(<out-var>)
#
# The folders that join the build, in an order that lets every folder see the targets it needs:
# each modules/*, physics/*, envs/* and learners/* folder that has a CMakeLists.txt. Nobody edits a
# list to add one. A folder comes after every folder it depends on, and it depends on a folder when
#   - its CMakeLists.txt names that folder's module (DEPS mimic.x, an if(TARGET mimic_x) guard), or
#   - one of its sources imports that module (`import mimic.x;`), which is how learners/cli's
#     subcommands join the binary.
# A folder's module is the NAME of its mimic_module() call. Folders that do not depend on each
# other keep the layer order (modules, physics, envs, learners) and then their names' order, so
# the result does not depend on the file system. A dependency cycle is a configure error that
# names the folders involved.
function(mimic_discover_layers out)
  set(root "${CMAKE_CURRENT_SOURCE_DIR}")
  set(folders)
  foreach(group IN ITEMS modules physics envs learners)
    file(GLOB children LIST_DIRECTORIES true RELATIVE "${root}" CONFIGURE_DEPENDS "${root}/${group}/*")
    list(SORT children)
    foreach(child IN LISTS children)
      if(EXISTS "${root}/${child}/CMakeLists.txt")
        list(APPEND folders "${child}")
      endif()
    endforeach()
  endforeach()

  # Which folder provides which module (by target name, mimic.x.y -> mimic_x_y).
  foreach(folder IN LISTS folders)
    file(READ "${root}/${folder}/CMakeLists.txt" text)
    string(REGEX MATCHALL "NAME[ \t\r\n]+mimic(\\.[a-z0-9_]+)+" declared "${text}")
    foreach(decl IN LISTS declared)
      string(REGEX REPLACE "^NAME[ \t\r\n]+" "" name "${decl}")
      string(REPLACE "." "_" target "${name}")
      if(DEFINED _provider_${target})
        message(FATAL_ERROR "mimic: module ${name} is declared by both ${_provider_${target}} and ${folder}")
      endif()
      set(_provider_${target} "${folder}")
    endforeach()
  endforeach()

  # Each folder's dependencies on other folders (comments do not count).
  foreach(folder IN LISTS folders)
    file(STRINGS "${root}/${folder}/CMakeLists.txt" lines)
    set(refs)
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "#.*$" "" line "${line}")
      string(REGEX MATCHALL "mimic[._][a-z0-9_.]*[a-z0-9_]" line_refs "${line}")
      list(APPEND refs ${line_refs})
    endforeach()
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS "${root}/${folder}/*.cpp" "${root}/${folder}/*.cppm"
         "${root}/${folder}/*.h")
    mimic_imported_modules(imported ${sources})
    list(APPEND refs ${imported})
    set(deps)
    foreach(ref IN LISTS refs)
      string(REPLACE "." "_" target "${ref}")
      if(DEFINED _provider_${target} AND NOT _provider_${target} STREQUAL folder)
        list(APPEND deps "${_provider_${target}}")
      endif()
    endforeach()
    list(REMOVE_DUPLICATES deps)
    string(MAKE_C_IDENTIFIER "${folder}" key)
    set(_deps_${key} "${deps}")
  endforeach()

  # Kahn's algorithm, always taking the first ready folder of the layer-ordered list.
  set(ordered)
  set(pending ${folders})
  while(pending)
    set(picked "")
    foreach(folder IN LISTS pending)
      string(MAKE_C_IDENTIFIER "${folder}" key)
      set(ready TRUE)
      foreach(dep IN LISTS _deps_${key})
        if(NOT dep IN_LIST ordered)
          set(ready FALSE)
          break()
        endif()
      endforeach()
      if(ready)
        set(picked "${folder}")
        break()
      endif()
    endforeach()
    if(NOT picked)
      set(cycle)
      foreach(folder IN LISTS pending)
        string(MAKE_C_IDENTIFIER "${folder}" key)
        list(APPEND cycle "${folder} -> (${_deps_${key}})")
      endforeach()
      list(JOIN cycle "; " cycle)
      message(FATAL_ERROR "mimic: dependency cycle among these folders: ${cycle}")
    endif()
    list(APPEND ordered "${picked}")
    list(REMOVE_ITEM pending "${picked}")
  endwhile()
  set(${out} "${ordered}" PARENT_SCOPE)
endfunction()

# mimic_imported_modules(<out-var> <file>...)
#
# The mimic modules the files import (`import mimic.x;`, `export import mimic.x;`), dotted, each
# once. Partition imports (`import :part;`) are not modules of their own and are skipped.
function(mimic_imported_modules out)
  set(names)
  foreach(file IN LISTS ARGN)
    file(STRINGS "${file}" imports REGEX "^[ \t]*(export[ \t]+)?import[ \t]+mimic(\\.[a-z0-9_]+)+[ \t]*;")
    foreach(line IN LISTS imports)
      string(REGEX MATCH "mimic(\\.[a-z0-9_]+)+" name "${line}")
      list(APPEND names "${name}")
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES names)
  set(${out} "${names}" PARENT_SCOPE)
endfunction()
