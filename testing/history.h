// Why a pixel has its value: the fragment history of one pixel over a frame's draws, as text for
// probe failures. The pipeline keeps the machinery (pipeline/history.h, shared with `penumbra
// explain`); the test kit offers it under its own names.
#pragma once

#include "pipeline/history.h"

namespace penumbra::testkit {

using penumbra::CommandHistory;
using penumbra::describe_draw;
using penumbra::format_history;
using penumbra::pixel_value;
using penumbra::PixelValue;
using penumbra::to_string;

}  // namespace penumbra::testkit
