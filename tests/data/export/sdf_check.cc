// sdf_check FILE.sdf: load an SDF file with libsdformat 12 (Gazebo's own
// parser), strictly: warnings and unrecognised elements count as errors.
// Prints every error to stderr and exits 1 if there is any. Otherwise prints,
// on stdout, the parser's view of the file:
//
//   worlds N
//   models N
//   model NAME links L visuals V collisions C static S
//   V MODEL NAME TYPE K x1 y1 z1 ... xK yK zK
//   C MODEL NAME TYPE K x1 y1 z1 ...
//
// one V line per visual and one C line per collision, TYPE `box` or
// `polyline`, followed by the corners of the geometry in the world frame:
// the 8 corners of a box, or every polyline point at the bottom and then at
// the top of its extrusion. Corners are placed with the poses as the parser
// resolves them (the visual in its model's frame, the model in the world).
//
// libsdformat 12's object model has no polyline class (its Geometry type is
// EMPTY for one), so a polyline's points and height are read from the
// parsed element tree, which the parser has checked against the SDF schema.
#include <sdf/sdf.hh>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using ignition::math::Pose3d;
using ignition::math::Vector3d;

static Vector3d place(const Pose3d &model, const Pose3d &local, const Vector3d &p) {
  Vector3d in_model = local.Pos() + local.Rot().RotateVector(p);
  return model.Pos() + model.Rot().RotateVector(in_model);
}

// Corners of `geom` placed by `model` and `local`; the type in `type`.
static bool corners(const sdf::Geometry *geom, const Pose3d &model, const Pose3d &local,
                    std::string &type, std::vector<Vector3d> &out) {
  if (geom->Type() == sdf::GeometryType::BOX && geom->BoxShape() != nullptr) {
    type = "box";
    Vector3d h = geom->BoxShape()->Size() / 2.0;
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        for (int sz = -1; sz <= 1; sz += 2)
          out.push_back(place(model, local, Vector3d(sx * h.X(), sy * h.Y(), sz * h.Z())));
    return true;
  }
  sdf::ElementPtr el = geom->Element();
  if (el && el->HasElement("polyline")) {
    type = "polyline";
    sdf::ElementPtr pl = el->GetElement("polyline");
    double height = pl->Get<double>("height");
    std::vector<ignition::math::Vector2d> pts;
    for (sdf::ElementPtr p = pl->GetElementImpl("point"); p; p = p->GetNextElement("point"))
      pts.push_back(p->Get<ignition::math::Vector2d>());
    for (double z : {0.0, height})
      for (const auto &p : pts)
        out.push_back(place(model, local, Vector3d(p.X(), p.Y(), z)));
    return !pts.empty();
  }
  return false;
}

static void print_line(char tag, const std::string &model, const std::string &name,
                       const std::string &type, const std::vector<Vector3d> &cs) {
  std::printf("%c %s %s %s %zu", tag, model.c_str(), name.c_str(), type.c_str(), cs.size());
  for (const auto &c : cs) std::printf(" %.9f %.9f %.9f", c.X(), c.Y(), c.Z());
  std::printf("\n");
}

int main(int argc, char **argv) {
  if (argc != 2) {
    std::cerr << "usage: sdf_check FILE.sdf\n";
    return 2;
  }
  sdf::ParserConfig config;
  config.SetWarningsPolicy(sdf::EnforcementPolicy::ERR);
  config.SetUnrecognizedElementsPolicy(sdf::EnforcementPolicy::ERR);
  config.SetDeprecatedElementsPolicy(sdf::EnforcementPolicy::ERR);
  sdf::Root root;
  sdf::Errors errors = root.Load(argv[1], config);
  for (const auto &e : errors) std::cerr << "error: " << e << "\n";
  if (!errors.empty()) return 1;
  int bad = 0;
  std::printf("worlds %llu\n", static_cast<unsigned long long>(root.WorldCount()));
  for (uint64_t w = 0; w < root.WorldCount(); ++w) {
    const sdf::World *world = root.WorldByIndex(w);
    std::printf("models %llu\n", static_cast<unsigned long long>(world->ModelCount()));
    for (uint64_t m = 0; m < world->ModelCount(); ++m) {
      const sdf::Model *model = world->ModelByIndex(m);
      Pose3d model_pose;
      for (const auto &e : model->SemanticPose().Resolve(model_pose, "world")) {
        std::cerr << "error: " << e << "\n";
        ++bad;
      }
      uint64_t visuals = 0, collisions = 0;
      for (uint64_t l = 0; l < model->LinkCount(); ++l) {
        const sdf::Link *link = model->LinkByIndex(l);
        visuals += link->VisualCount();
        collisions += link->CollisionCount();
      }
      std::printf("model %s links %llu visuals %llu collisions %llu static %d\n",
                  model->Name().c_str(), static_cast<unsigned long long>(model->LinkCount()),
                  static_cast<unsigned long long>(visuals),
                  static_cast<unsigned long long>(collisions), model->Static() ? 1 : 0);
      for (uint64_t l = 0; l < model->LinkCount(); ++l) {
        const sdf::Link *link = model->LinkByIndex(l);
        for (uint64_t v = 0; v < link->VisualCount(); ++v) {
          const sdf::Visual *vis = link->VisualByIndex(v);
          Pose3d local;
          for (const auto &e : vis->SemanticPose().Resolve(local, "__model__")) {
            std::cerr << "error: " << e << "\n";
            ++bad;
          }
          std::string type;
          std::vector<Vector3d> cs;
          if (!corners(vis->Geom(), model_pose, local, type, cs)) {
            std::cerr << "error: visual " << vis->Name() << " has no box or polyline\n";
            ++bad;
          }
          print_line('V', model->Name(), vis->Name(), type, cs);
        }
        for (uint64_t c = 0; c < link->CollisionCount(); ++c) {
          const sdf::Collision *col = link->CollisionByIndex(c);
          Pose3d local;
          for (const auto &e : col->SemanticPose().Resolve(local, "__model__")) {
            std::cerr << "error: " << e << "\n";
            ++bad;
          }
          std::string type;
          std::vector<Vector3d> cs;
          if (!corners(col->Geom(), model_pose, local, type, cs)) {
            std::cerr << "error: collision " << col->Name() << " has no box or polyline\n";
            ++bad;
          }
          print_line('C', model->Name(), col->Name(), type, cs);
        }
      }
    }
  }
  return bad == 0 ? 0 : 1;
}
