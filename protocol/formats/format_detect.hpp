#pragma once
// Telling formats apart. Magic first (AG50xDATA_V00, EST_File, HIERARCHY), then the extension:
// .amp -> AG500 amp, .pos -> AG500 pos, .txt -> Carstens text, .ema/.est -> EST_Track,
// .bvh -> BVH.
#include <string>

#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

// The format of an existing file: magic, then extension. Auto when neither tells.
// Throws FormatError when the file cannot be opened.
SweepFormat detectFormat(const std::string& path);
// By extension only (case-insensitive); Auto when unknown. .amp/.pos give the AG500 variants.
SweepFormat formatForExtension(const std::string& path);

// Peeks at the start of an open file (and rewinds): Ag50xAmp/Ag50xPos for the AG50x magic
// (Calf_Channel_ lines decide), else `fallback`.
SweepFormat sniffBinaryFormat(detail::BinaryFileReader& file, SweepFormat fallback);

}  // namespace emalive::protocol
