// Python bindings of the simulation core (module swimkit._sim). Batches step with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <memory>

#include "cavity.h"
#include "simulation.h"
#include "worker_pool.h"

namespace py = pybind11;
using namespace swimkit;

namespace {

using LinkTuple = std::tuple<std::string, double, double, double, double, double, double>;
using JointTuple = std::tuple<std::string, int, int, double, double, double, double, double, double, double, double>;

SwimmerSpec spec_from_tuples(const std::vector<LinkTuple>& links, const std::vector<JointTuple>& joints) {
  SwimmerSpec s;
  for (const auto& l : links)
    s.links.push_back({std::get<0>(l), Capsule{Vec2(std::get<1>(l), std::get<2>(l)), Vec2(std::get<3>(l), std::get<4>(l)), std::get<5>(l)},
                       std::get<6>(l)});
  for (const auto& j : joints) {
    JointSpec js;
    std::tie(js.name, js.parent_link, js.child_link, js.anchor.x(), js.anchor.y(), js.rest_angle, js.lower, js.upper,
             js.torque_limit, js.kp, js.kd) = j;
    s.joints.push_back(js);
  }
  return s;
}

py::array_t<double> grid_array(const std::vector<double>& data, int rows, int cols, int row_offset, int stride, int col_offset) {
  // Returns a (cols x rows) array indexed [i, j] (x first), copied out of a padded buffer.
  py::array_t<double> out({cols, rows});
  auto m = out.mutable_unchecked<2>();
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) m(i, j) = data[(size_t)(j + row_offset) * stride + i + col_offset];
  return out;
}

py::list trace_list(const std::vector<SubstepTrace>& trace) {
  py::list out;
  for (const SubstepTrace& t : trace) {
    py::dict d;
    d["dt"] = t.dt;
    d["water_speed"] = t.water_speed;
    d["water_speed_fraction"] = t.water_speed_fraction;
    d["solid_speed"] = t.solid_speed;
    d["surface_speed"] = t.surface_speed;
    d["cfl"] = t.cfl;
    d["solver_iters"] = t.solver_iters;
    d["solver_residual"] = t.solver_residual;
    d["solver_converged"] = t.solver_converged;
    d["min_pivot"] = t.min_pivot;
    d["mt_condition"] = t.mt_condition;
    d["body_energy"] = t.body_energy;
    d["fluid_energy"] = t.fluid_energy;
    d["min_fraction"] = t.min_fraction;
    d["small_faces"] = t.small_faces;
    d["min_cell_weight"] = t.min_cell_weight;
    d["overlap_faces"] = t.overlap_faces;
    out.append(d);
  }
  return out;
}

py::dict report_dict(const StepReport& r) {
  py::dict d;
  if (!r.trace.empty()) d["trace"] = trace_list(r.trace);
  d["substeps"] = r.substeps;
  d["solver_iters_mean"] = r.solver_iters_mean;
  d["power"] = r.power;
  d["diverged"] = r.diverged;
  d["reason"] = r.reason;
  return d;
}

// N independent simulations stepped on a few threads; each thread owns a contiguous slice.
struct SimBatch {
  std::vector<std::shared_ptr<Simulation>> sims;
  int threads = 1;
  std::vector<StepReport> reports;
  std::unique_ptr<WorkerPool> pool;  // created on the first step, reused by every later one

  void step(const Eigen::Ref<const Eigen::MatrixXd>& targets, const Eigen::Ref<const Eigen::VectorXd>& aid) {
    const int n = (int)sims.size();
    if (targets.rows() != n || aid.size() != n) throw std::invalid_argument("batch step: one row of targets and one aid per simulation");
    if (n && targets.cols() != sims[0]->num_hinges()) throw std::invalid_argument("batch step: targets has the wrong number of hinges");
    reports.assign(n, StepReport());
    std::vector<std::string> errors(n);
    const std::function<void(int)> work = [&](int i) {
      try {
        reports[i] = sims[i]->step(targets.row(i).transpose(), aid[i]);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      } catch (...) {  // nothing may escape into a worker thread (that would terminate the process)
        errors[i] = "unknown error";
      }
    };
    // After a fork the child has none of the parent's pool threads: leave that pool unjoined (its
    // threads do not exist here) and start a new one.
    if (pool && !pool->owned_by_this_process()) (void)pool.release();
    if (!pool) pool = std::make_unique<WorkerPool>(std::max(1, std::min(threads, n)));
    {
      py::gil_scoped_release release;
      pool->run(n, work);
    }
    for (int i = 0; i < n; ++i)
      if (!errors[i].empty()) throw std::runtime_error("simulation " + std::to_string(i) + ": " + errors[i]);
  }
};

}  // namespace

PYBIND11_MODULE(_sim, m) {
  m.doc() = "swimkit simulation core: Pinocchio swimmers, MAC-grid fluid with two-way coupling, simplified hydrodynamics";

  py::class_<SwimmerSpec>(m, "SwimmerSpec")
      .def(py::init(&spec_from_tuples), py::arg("links"), py::arg("joints"))
      .def_property_readonly("num_links", [](const SwimmerSpec& s) { return s.links.size(); })
      .def_property_readonly("num_joints", [](const SwimmerSpec& s) { return s.joints.size(); });

  py::enum_<Hydro>(m, "Hydro").value("cfd", Hydro::Cfd).value("simplified", Hydro::Simplified);
  py::enum_<Advection>(m, "Advection").value("semi_lagrangian", Advection::SemiLagrangian).value("maccormack", Advection::MacCormack);

  py::class_<SimSettings>(m, "SimSettings")
      .def(py::init<>())
      .def_readwrite("hydro", &SimSettings::hydro)
      .def_readwrite("grid", &SimSettings::grid)
      .def_readwrite("extent", &SimSettings::extent)
      .def_readwrite("fluid_density", &SimSettings::fluid_density)
      .def_readwrite("viscosity", &SimSettings::viscosity)
      .def_readwrite("control_dt", &SimSettings::control_dt)
      .def_readwrite("cfl", &SimSettings::cfl)
      .def_readwrite("max_substeps", &SimSettings::max_substeps)
      .def_readwrite("min_face_fraction", &SimSettings::min_face_fraction)
      .def_readwrite("advection", &SimSettings::advection)
      .def_readwrite("solver_tol", &SimSettings::solver_tol)
      .def_readwrite("solver_max_iters", &SimSettings::solver_max_iters)
      .def_readwrite("simplified_substeps", &SimSettings::simplified_substeps)
      .def_readwrite("drag_normal", &SimSettings::drag_normal)
      .def_readwrite("drag_tangent", &SimSettings::drag_tangent)
      .def_readwrite("drag_elements_per_side", &SimSettings::drag_elements_per_side)
      .def_readwrite("divergence_speed", &SimSettings::divergence_speed)
      .def_readwrite("simd", &SimSettings::simd)
      .def_readwrite("trace", &SimSettings::trace);

  py::class_<Simulation, std::shared_ptr<Simulation>>(m, "Simulation")
      .def(py::init<const SwimmerSpec&, const SimSettings&>(), py::arg("spec"), py::arg("settings"))
      .def("reset", &Simulation::reset, py::arg("root_pose"), py::arg("hinge_angles"), py::arg("velocity"), py::arg("clear_fluid") = true)
      .def("set_state", &Simulation::set_state, py::arg("q"), py::arg("v"))
      .def("clear_fluid", &Simulation::clear_fluid)
      .def("step", [](Simulation& s, const Eigen::VectorXd& t, double aid) {
             StepReport r;
             {
               py::gil_scoped_release release;
               r = s.step(t, aid);
             }
             return report_dict(r);
           },
           py::arg("hinge_targets"), py::arg("aid_velocity") = 0.0)
      .def_property_readonly("nq", &Simulation::nq)
      .def_property_readonly("nv", &Simulation::nv)
      .def_property_readonly("num_hinges", &Simulation::num_hinges)
      .def_property_readonly("num_links", &Simulation::num_links)
      .def_property_readonly("hinge_q_index", [](const Simulation& s) {
        std::vector<int> out;
        for (const Hinge& h : s.hinges()) out.push_back(h.q_index);
        return out;
      })
      .def_property_readonly("hinge_v_index", [](const Simulation& s) {
        std::vector<int> out;
        for (const Hinge& h : s.hinges()) out.push_back(h.v_index);
        return out;
      })
      .def_property_readonly("total_mass", &Simulation::total_mass)
      .def_property_readonly("q", &Simulation::q)
      .def_property_readonly("v", &Simulation::v)
      .def("root_pose", &Simulation::root_pose)
      .def("link_poses", [](const Simulation& s) {
        auto poses = s.link_poses();
        py::array_t<double> out({(py::ssize_t)poses.size(), (py::ssize_t)3});
        auto m = out.mutable_unchecked<2>();
        for (size_t k = 0; k < poses.size(); ++k)
          for (int c = 0; c < 3; ++c) m(k, c) = poses[k][c];
        return out;
      })
      .def("com", [](Simulation& s) {
        Eigen::Vector2d vel;
        Eigen::Vector2d pos = s.com(&vel);
        return py::make_tuple(pos, vel);
      })
      .def("body_energy", &Simulation::body_energy)
      .def("fluid_energy", &Simulation::fluid_energy)
      .def("fluid_origin", [](const Simulation& s) { return py::make_tuple(s.fluid().ox, s.fluid().oy); })
      .def_property_readonly("dx", [](const Simulation& s) { return s.fluid().dx; })
      .def("fluid_u", [](const Simulation& s) { const auto& g = s.fluid(); return grid_array(g.u, g.ny, g.nx + 1, 1, g.nx + 1, 0); })
      .def("fluid_v", [](const Simulation& s) { const auto& g = s.fluid(); return grid_array(g.v, g.ny + 1, g.nx, 0, g.nx + 2, 1); })
      .def("set_fluid_velocity", [](Simulation& s, py::array_t<double> u, py::array_t<double> v) {
        auto& g = s.fluid_mut();
        auto U = u.unchecked<2>();
        auto V = v.unchecked<2>();
        if (U.shape(0) != g.nx + 1 || U.shape(1) != g.ny || V.shape(0) != g.nx || V.shape(1) != g.ny + 1)
          throw std::invalid_argument("fluid velocity arrays must be (nx+1, ny) and (nx, ny+1)");
        for (int j = 0; j < g.ny; ++j) for (int i = 0; i <= g.nx; ++i) g.U(i, j) = U(i, j);
        for (int j = 0; j <= g.ny; ++j) for (int i = 0; i < g.nx; ++i) g.V(i, j) = V(i, j);
        fluid_fill_ghosts(g);
      })
      .def("vorticity", [](const Simulation& s) {
        std::vector<double> w;
        fluid_vorticity(s.fluid(), w);
        const auto& g = s.fluid();
        return grid_array(w, g.ny + 1, g.nx + 1, 0, g.nx + 1, 0);
      })
      .def("face_fractions", [](const Simulation& s) {
        const auto& g = s.fluid();
        const auto& c = s.coverage();
        return py::make_tuple(grid_array(c.wu, g.ny, g.nx + 1, 0, g.nx + 1, 0), grid_array(c.wv, g.ny + 1, g.nx, 0, g.nx, 0));
      })
      .def("pressure", [](const Simulation& s) {
        const auto& g = s.fluid();
        if (s.pressure().empty()) return py::array_t<double>(std::vector<py::ssize_t>{g.nx, g.ny});
        return grid_array(s.pressure(), g.ny, g.nx, 0, g.nx, 0);
      });

  py::class_<SimBatch>(m, "SimBatch")
      .def(py::init([](std::vector<std::shared_ptr<Simulation>> sims, int threads) {
             if (sims.empty()) throw std::invalid_argument("a batch needs at least one simulation");
             SimBatch b;
             b.sims = std::move(sims);
             b.threads = threads;
             return b;
           }),
           py::arg("sims"), py::arg("threads"))
      .def("traces", [](const SimBatch& b) {
        // Sub-step traces of the last step, one list per simulation (empty unless SimSettings::trace).
        py::list out;
        for (const StepReport& r : b.reports) out.append(trace_list(r.trace));
        return out;
      })
      .def("step", [](SimBatch& b, const Eigen::MatrixXd& targets, const Eigen::VectorXd& aid) {
        b.step(targets, aid);
        const size_t n = b.reports.size();
        py::array_t<int> substeps(n);
        py::array_t<double> iters(n), power(n);
        py::array_t<bool> diverged(n);
        py::list reasons;
        for (size_t i = 0; i < n; ++i) {
          substeps.mutable_at(i) = b.reports[i].substeps;
          iters.mutable_at(i) = b.reports[i].solver_iters_mean;
          power.mutable_at(i) = b.reports[i].power;
          diverged.mutable_at(i) = b.reports[i].diverged;
          reasons.append(b.reports[i].reason);
        }
        // Stacked state so the vectorised task needs no per-simulation Python calls.
        const auto& s0 = *b.sims[0];
        py::array_t<double> q({(py::ssize_t)n, (py::ssize_t)s0.nq()}), v({(py::ssize_t)n, (py::ssize_t)s0.nv()});
        py::array_t<double> com({(py::ssize_t)n, (py::ssize_t)2}), vcom({(py::ssize_t)n, (py::ssize_t)2});
        auto Q = q.mutable_unchecked<2>();
        auto Vv = v.mutable_unchecked<2>();
        auto C = com.mutable_unchecked<2>();
        auto VC = vcom.mutable_unchecked<2>();
        for (size_t i = 0; i < n; ++i) {
          Simulation& s = *b.sims[i];
          for (int k = 0; k < s.nq(); ++k) Q(i, k) = s.q()[k];
          for (int k = 0; k < s.nv(); ++k) Vv(i, k) = s.v()[k];
          Eigen::Vector2d cv;
          const Eigen::Vector2d cp = s.com(&cv);
          C(i, 0) = cp.x(); C(i, 1) = cp.y(); VC(i, 0) = cv.x(); VC(i, 1) = cv.y();
        }
        py::dict d;
        d["q"] = q;
        d["v"] = v;
        d["com"] = com;
        d["com_velocity"] = vcom;
        d["substeps"] = substeps;
        d["solver_iters_mean"] = iters;
        d["power"] = power;
        d["diverged"] = diverged;
        d["reason"] = reasons;
        return d;
      });

  m.def("cavity_run", [](int n, double re, double t_end, double cfl, Advection scheme, double tol) {
          CavityResult r;
          {
            py::gil_scoped_release release;
            r = cavity_run(n, re, t_end, cfl, scheme, tol);
          }
          py::dict d;
          d["y"] = r.y; d["u_centre"] = r.u_centre; d["x"] = r.x; d["v_centre"] = r.v_centre;
          d["steps"] = r.steps; d["time"] = r.time; d["change_rate"] = r.change_rate; d["solver_iters_mean"] = r.solver_iters_mean;
          return d;
        },
        py::arg("n"), py::arg("reynolds"), py::arg("t_end") = 30.0, py::arg("cfl") = 0.5,
        py::arg("advection") = Advection::MacCormack, py::arg("tol") = 1e-6);
}
