#include "campaign/hdf5_table.h"

#include <hdf5.h>

#include <memory>

namespace parasim::campaign {
namespace {

// Closes an HDF5 identifier on every path out.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack to stderr by default; the errors here become Status messages.
struct QuietErrors {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

Status Failed(const std::string& path, const std::string& what) {
  return InternalError(path + ": HDF5: cannot " + what);
}

}  // namespace

Status WriteHdf5Table(const std::string& path, const Hdf5Table& table) {
  QuietErrors quiet;
  Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return Failed(path, "create the file");
  // No modification times in the objects' headers: the same table gives the same bytes (the
  // shards merged on a cluster and a run on one machine write identical files).
  Id group_plist(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  Id set_plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!group_plist.ok() || !set_plist.ok() ||
      H5Pset_obj_track_times(group_plist.get(), false) < 0 ||
      H5Pset_obj_track_times(set_plist.get(), false) < 0) {
    return Failed(path, "make the property lists");
  }
  Id group(H5Gcreate2(file.get(), "runs", H5P_DEFAULT, group_plist.get(), H5P_DEFAULT), H5Gclose);
  if (!group.ok()) return Failed(path, "create the group /runs");
  for (std::size_t c = 0; c < table.number_names.size(); ++c) {
    const std::vector<double>& column = table.number_columns[c];
    const hsize_t size = column.size();
    Id space(H5Screate_simple(1, &size, nullptr), H5Sclose);
    Id set(H5Dcreate2(group.get(), table.number_names[c].c_str(), H5T_IEEE_F64LE, space.get(),
                      H5P_DEFAULT, set_plist.get(), H5P_DEFAULT),
           H5Dclose);
    if (!space.ok() || !set.ok() ||
        H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, column.data()) < 0) {
      return Failed(path, "write the column " + table.number_names[c]);
    }
  }
  Id string_type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!string_type.ok() || H5Tset_size(string_type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(string_type.get(), H5T_CSET_UTF8) < 0) {
    return Failed(path, "make a string type");
  }
  for (std::size_t c = 0; c < table.text_names.size(); ++c) {
    std::vector<const char*> cells;
    for (const std::string& s : table.text_columns[c]) cells.push_back(s.c_str());
    const hsize_t size = cells.size();
    Id space(H5Screate_simple(1, &size, nullptr), H5Sclose);
    Id set(H5Dcreate2(group.get(), table.text_names[c].c_str(), string_type.get(), space.get(),
                      H5P_DEFAULT, set_plist.get(), H5P_DEFAULT),
           H5Dclose);
    if (!space.ok() || !set.ok() ||
        H5Dwrite(set.get(), string_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, cells.data()) < 0) {
      return Failed(path, "write the column " + table.text_names[c]);
    }
  }
  for (const auto& [name, value] : table.attributes) {
    Id space(H5Screate(H5S_SCALAR), H5Sclose);
    Id attribute(H5Acreate2(file.get(), name.c_str(), string_type.get(), space.get(), H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Aclose);
    const char* text = value.c_str();
    if (!space.ok() || !attribute.ok() || H5Awrite(attribute.get(), string_type.get(), &text) < 0) {
      return Failed(path, "write the attribute " + name);
    }
  }
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) return Failed(path, "flush the file");
  return OkStatus();
}

StatusOr<std::vector<double>> ReadHdf5Column(const std::string& path, const std::string& name) {
  QuietErrors quiet;
  Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return Failed(path, "open the file");
  Id set(H5Dopen2(file.get(), ("runs/" + name).c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return Failed(path, "open the column " + name);
  Id space(H5Dget_space(set.get()), H5Sclose);
  hsize_t size = 0;
  if (!space.ok() || H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Sget_simple_extent_dims(space.get(), &size, nullptr) < 0) {
    return Failed(path, "read the shape of " + name);
  }
  std::vector<double> column(size);
  if (H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, column.data()) < 0) {
    return Failed(path, "read the column " + name);
  }
  return column;
}

}  // namespace parasim::campaign
