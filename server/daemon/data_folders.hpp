#pragma once
// Where emalive finds the files it ships: the built viewer and the config folder (layouts/,
// rigs/, assets/, default.json). Each is looked for, in order:
//   1. the environment: $EMALIVE_WEB_ROOT (the viewer), $EMALIVE_CONFIG_DIR (the config folder);
//   2. the working directory, as in a checkout: ./web-client/dist, ./config;
//   3. the installed share folder beside the program: <prefix>/bin/emalive ->
//      <prefix>/share/emalive/{web,config} (the .deb: /usr/share/emalive, scripts/package.sh);
//   4. the source tree the program was built from.
// The first that exists wins; when none does, the source tree's path is returned (the caller's
// error or the hub's "viewer not built" page then names it).
#include <filesystem>

namespace emalive::server {

std::filesystem::path defaultWebRoot();
std::filesystem::path configFolder();
// configFolder()/layouts, unless $EMALIVE_LAYOUT_DIR names another.
std::filesystem::path layoutsFolder();
// <prefix>/share/emalive when the running program is <prefix>/bin/emalive and that folder
// exists; empty otherwise.
std::filesystem::path installedShareFolder();
// The same for a program at `exe`.
std::filesystem::path installedShareFolderFor(const std::filesystem::path& exe);

}  // namespace emalive::server
