// The encoder factory: reads back a CodeEncoder (binary_code.h) written by CodeEncoder::Write,
// dispatching on the kind it stored ("semantic": rbm.h's SemanticHasher, "lsh": lsh.h's
// LshHasher).
//
// Why a file of its own: the interface (binary_code.h) must not know its implementations,
// which include it; only this factory knows them all.
#pragma once

#include <memory>
#include <string>

#include "core/model_folder.h"
#include "localize/binary/binary_code.h"

namespace slowmark::binary {

// Reads the encoder stored under `prefix`; throws Error naming model.json and the field
// '<prefix>.kind' for an unknown kind (and the reader's errors for a damaged one).
std::unique_ptr<CodeEncoder> ReadEncoder(const ModelReader& reader, const std::string& prefix);

}  // namespace slowmark::binary
