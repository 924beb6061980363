# The rooms of the tree and the one rule of their includes
# (docs/architecture.md, tools/check_layers.py).
#
# A room is a folder and the targets built from it. A file of a room may
# include the files of its own room and of the rooms whose targets its own
# targets link directly: what target_link_libraries names is the rule, and
# the only place it is written. An INTERFACE target that is no room (ariso_core,
# "everything, for the programs") stands for what it links.
#
#   ariso_room(server ariso_service ariso-server)   # after the targets exist (again: more)
#   ...
#   ariso_check_layers()                            # once, at the end
#
# ariso_check_layers writes the rooms to ${CMAKE_BINARY_DIR}/layer_rules.json
# and makes every room's target wait for tools/check_layers.py, so that an
# include pointing the wrong way fails the build before anything compiles.

function(ariso_room folder)
  set(targets)
  foreach(t IN LISTS ARGN)
    if(TARGET ${t})
      list(APPEND targets ${t})
    endif()
  endforeach()
  if(targets)
    get_property(folders GLOBAL PROPERTY ARISO_ROOMS)
    if(NOT folder IN_LIST folders)
      set_property(GLOBAL APPEND PROPERTY ARISO_ROOMS ${folder})
    endif()
    string(MAKE_C_IDENTIFIER "${folder}" key)
    set_property(GLOBAL APPEND PROPERTY ARISO_ROOM_${key} ${targets})
    foreach(t IN LISTS targets)
      set_property(GLOBAL PROPERTY ARISO_ROOM_OF_${t} ${folder})
    endforeach()
  endif()
endfunction()

# The rooms `target` links directly, through INTERFACE targets that are no room.
function(_ariso_linked_rooms target out)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  else()
    get_target_property(libs ${target} LINK_LIBRARIES)
  endif()
  set(rooms)
  foreach(lib IN LISTS libs)
    if(NOT TARGET ${lib})
      continue()
    endif()
    get_property(room GLOBAL PROPERTY ARISO_ROOM_OF_${lib})
    get_target_property(lib_type ${lib} TYPE)
    if(room)
      list(APPEND rooms ${room})
    elseif(lib_type STREQUAL "INTERFACE_LIBRARY" AND lib MATCHES "^ariso_")
      _ariso_linked_rooms(${lib} through)
      list(APPEND rooms ${through})
    endif()
  endforeach()
  set(${out} ${rooms} PARENT_SCOPE)
endfunction()

function(ariso_check_layers)
  get_property(folders GLOBAL PROPERTY ARISO_ROOMS)
  set(json "{\"rooms\": [")
  set(sep "")
  set(sources)
  set(all_targets)
  foreach(folder IN LISTS folders)
    string(MAKE_C_IDENTIFIER "${folder}" key)
    get_property(targets GLOBAL PROPERTY ARISO_ROOM_${key})
    set(may)
    foreach(t IN LISTS targets)
      _ariso_linked_rooms(${t} linked)
      list(APPEND may ${linked})
    endforeach()
    list(REMOVE_DUPLICATES may)
    list(REMOVE_ITEM may ${folder})
    list(SORT may)
    list(JOIN targets "\", \"" targets_json)
    list(JOIN may "\", \"" may_json)
    if(may)
      set(may_json "\"${may_json}\"")
    endif()
    string(APPEND json "${sep}\n  {\"folder\": \"${folder}\", \"targets\": [\"${targets_json}\"], \"may_include\": [${may_json}]}")
    set(sep ",")
    file(GLOB room_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.h ${PROJECT_SOURCE_DIR}/${folder}/*.cc)
    list(APPEND sources ${room_sources})
    list(APPEND all_targets ${targets})
  endforeach()
  string(APPEND json "\n]}\n")
  set(rules ${CMAKE_BINARY_DIR}/layer_rules.json)
  file(WRITE ${rules} "${json}")
  set(stamp ${CMAKE_BINARY_DIR}/layer_check.stamp)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers.py --rules ${rules} --stamp ${stamp}
            ${PROJECT_SOURCE_DIR}
    DEPENDS ${rules} ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${sources}
    COMMENT "Checking that every include points where its room's targets link (tools/check_layers.py)"
    VERBATIM)
  add_custom_target(ariso_layer_check ALL DEPENDS ${stamp})
  foreach(t IN LISTS all_targets)
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      add_dependencies(${t} ariso_layer_check)
    endif()
  endforeach()
endfunction()
