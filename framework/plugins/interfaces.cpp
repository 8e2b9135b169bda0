// Home of the registries of the framework's plugin interfaces (one static each, in this library).
#include "framework/modality/dataset_adapter.h"

namespace egom2p {

template class Registry<DatasetAdapter>;

}  // namespace egom2p
