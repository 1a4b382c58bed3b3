// grainflow._engine — the nanobind extension module. Each layer binds its own
// names in bind_<layer>.cpp; this file only assembles them.
#include <nanobind/nanobind.h>

#include "grainflow/core/error.hpp"
#include "grainflow/parallel/comm.hpp"

namespace nb = nanobind;

void bind_base(nb::module_& m);
void bind_dem(nb::module_& m);
void bind_coupling(nb::module_& m);
void bind_io(nb::module_& m);
void bind_sim(nb::module_& m);
void bind_case(nb::module_& m);

NB_MODULE(_engine, m) {
  m.doc() = "grainflow C++ engine";
  m.attr("__version__") = GF_VERSION;
  gf::parallel::ensure_mpi_initialized();
  // nanobind tries translators newest first: the base class goes first so
  // that the derived errors registered after it win.
  nb::exception<gf::core::Error>(m, "EngineError", PyExc_RuntimeError);
  // InputError carries the case key (.key) so that the case layer reports it as the schema does.
  // The module attribute keeps the type alive; the translator only borrows it.
  static nb::handle input_error;
  input_error = nb::exception<gf::core::InputError>(m, "InputError", PyExc_ValueError);
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const gf::core::InputError& e) {
      nb::object exc = nb::borrow(input_error)(nb::str(e.what()));
      exc.attr("key") = nb::str(e.key().c_str());
      PyErr_SetObject(input_error.ptr(), exc.ptr());
    }
  });
  nb::exception<gf::core::InstabilityError>(m, "InstabilityError", PyExc_RuntimeError);
  bind_base(m);
  bind_dem(m);
  bind_coupling(m);
  bind_io(m);
  bind_sim(m);
  bind_case(m);
}
