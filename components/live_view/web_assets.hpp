#pragma once
// The dashboard's files (web/), compiled in (web_assets.cpp.in): the vehicle's network has no
// internet, and an installed `fusion` needs no data folder.
#include <map>
#include <string>

#include "fusion/live/server.hpp"

namespace fusion::components::live_view {
std::map<std::string, live::Asset> webAssets();
}
