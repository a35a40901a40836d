#pragma once
// keylight's C++ API in one include: read a volume, open a device, render, compare.
//
//   const keylight::Volume volume = keylight::normalize(keylight::readVolume("head.nhdr"));
//   keylight::Renderer renderer(keylight::openContext(""), volume,
//                               keylight::builtinTransferFunction("ct-bone"));
//   keylight::RenderParams params; // METHOD.md's defaults; params.mode, .camera, .keyLight, ...
//   keylight::writeImage("head.png", renderer.render(params));
//
// Installed with `cmake --install`; find_package(Keylight CONFIG) gives Keylight::keylight.
#include "common/error.h"
#include "common/image.h"
#include "common/params.h"
#include "common/scene.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "common/volume_io.h"
#include "compare/image_diff.h"
#include "host/device.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
