// Where an ffrig program finds the data it ships with (the default config, the study's plot
// script). They sit at the same place relative to the executable in the build tree
// (build/bin/ -> build/share/ffrig/) as in an installed tree (PREFIX/bin/ ->
// PREFIX/share/ffrig/), so a moved or installed binary finds them and no absolute source or
// build path is compiled into it.
#pragma once

#include <string>

namespace ffrig {

/// The data folder: $FFRIG_DATA_DIR if set (tests, unusual layouts), else the folder at
/// FFRIG_BIN_TO_DATA_DIR (GNUInstallDirs' datadir/ffrig relative to bindir) from the running
/// executable's own folder (/proc/self/exe).
std::string data_dir();

/// data_dir()/name. @throws ConfigError naming the path looked at, when it is not there.
std::string data_file(const std::string& name);

}  // namespace ffrig
