// SPDX-License-Identifier: BSD-3-Clause
// The .lrp file: a fixed binary prologue, a JSON header describing the model, and a payload of
// little-endian float32 tables; a CRC-32 covers header and payload. docs/model-format.md.
#pragma once

#include <string>

#include "model.h"

namespace lrp {

// Serialises `model` (which must validate) into the bytes of a .lrp file.
std::string encode_model(const Model& model);

// Parses and validates the bytes of a .lrp file. On failure returns false and sets `error` to
// one sentence saying what is wrong (the caller prefixes the file name).
bool decode_model(const std::string& bytes, Model& model, std::string& error);

// File wrappers: errors are "PATH: what is wrong". write_model writes then renames.
// The model's identity: CRC-32 of its encoding, 8 hex digits (the checksum a file of this format
// version stores). Two models with the same identity render the same texture.
std::string model_identity(const Model& model);

bool read_model(const std::string& path, Model& model, std::string& error);
bool write_model(const std::string& path, const Model& model, std::string& error);

}  // namespace lrp
