#pragma once
// The column names pandas keeps in a PyTables HDF5 table: a Python pickle (protocol 0, the text
// form PyTables writes attributes in) of a list of tuples of strings, one tuple per column of
// the column MultiIndex, e.g. [("DLC_resnet50", "snout", "x"), ...]. Only that shape is read:
// strings, integers, floats, None, lists, tuples and dicts, memo PUT/GET; every other opcode,
// and any other protocol, is an InputError. No code is run and no object is built but those.

#include <string>
#include <vector>

namespace switchdyn {

// `what` names the attribute in errors, e.g. "dlc.h5: attribute values_block_0_kind".
std::vector<std::vector<std::string>> parse_pickled_column_tuples(const std::string& bytes, const std::string& what);

}  // namespace switchdyn
