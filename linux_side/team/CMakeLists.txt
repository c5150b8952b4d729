# linux_side/team: the RTDB shared across robots over Cyclone DDS (reflex-bridge), adaptive TDMA,
# and reflex-monitor (terminal, web page, MCAP record/replay). Targets: reflex_team_idl
# (idlc-generated C types), reflex_team (protocol library), reflex_team_rtdb (RTDB side: the view,
# world state, recordings), reflex_team_web (the HTTP server), reflex-bridge, reflex-monitor.
find_package(CycloneDDS REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

idlc_generate(TARGET reflex_team_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/reflex_team.idl WARNINGS no-implicit-extensibility)

# Text embedded in the binaries at configure time (re-run when the file changes): the IDL (the
# schema of MCAP recordings) and the web page.
set(REFLEX_TEAM_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
function(reflex_embed_text file header symbol)
  file(READ ${file} text)
  file(WRITE ${REFLEX_TEAM_GEN}/${header}.tmp
       "// Generated from ${file} at configure time. Do not edit.\n#pragma once\nnamespace reflex::team {\ninline constexpr const char* ${symbol} = R\"reflexembed(${text})reflexembed\";\n}\n")
  file(COPY_FILE ${REFLEX_TEAM_GEN}/${header}.tmp ${REFLEX_TEAM_GEN}/${header} ONLY_IF_DIFFERENT)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endfunction()
reflex_embed_text(${CMAKE_CURRENT_SOURCE_DIR}/idl/reflex_team.idl reflex_team_idl_text.hpp kTeamIdl)
reflex_embed_text(${CMAKE_CURRENT_SOURCE_DIR}/web/index.html reflex_web_page.hpp kWebPage)

add_library(reflex_team STATIC
  tdma.cpp
  peer_link.cpp
  sample_check.cpp
  team_config.cpp
  team_dds.cpp
  bridge.cpp)
target_include_directories(reflex_team PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_team PUBLIC reflex_shared reflex_team_idl CycloneDDS::ddsc nlohmann_json::nlohmann_json
                                   PRIVATE reflex_pipeline_core)
target_compile_definitions(reflex_team PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_target(reflex_team)

# The RTDB side (kept out of reflex_team so TDMA/validation tests need no RTDB): the monitor's
# view, the world-state composer, MCAP recordings.
add_library(reflex_team_rtdb STATIC team_view.cpp team_view_render.cpp item_json.cpp world_state.cpp mcap.cpp team_log.cpp)
target_include_directories(reflex_team_rtdb PRIVATE ${REFLEX_TEAM_GEN})
target_link_libraries(reflex_team_rtdb PUBLIC reflex_team reflex_rtdb)
reflex_target(reflex_team_rtdb)

add_library(reflex_team_web STATIC web_view.cpp)
target_include_directories(reflex_team_web PRIVATE ${REFLEX_TEAM_GEN})
target_link_libraries(reflex_team_web PUBLIC reflex_shared PRIVATE PkgConfig::HTTPLIB)
reflex_target(reflex_team_web)

add_executable(reflex-bridge bridge_main.cpp)
target_link_libraries(reflex-bridge PRIVATE reflex_team_rtdb CLI11::CLI11)
reflex_target(reflex-bridge)
add_executable(reflex-monitor monitor_main.cpp)
target_link_libraries(reflex-monitor PRIVATE reflex_team_rtdb reflex_team_web reflex_pipeline_core reflex_config CLI11::CLI11)
target_compile_definitions(reflex-monitor PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_target(reflex-monitor)
install(TARGETS reflex-bridge reflex-monitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/dds DESTINATION ${CMAKE_INSTALL_DATADIR}/reflex)
