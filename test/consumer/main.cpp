// Smallest possible user of an installed cgal_wm.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/generators.h>
#include <CGAL/subdivision_method_3.h>

#include <cgal_wm/pyramid.h>
#include <cgal_wm/watermark.h>

#include <iostream>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

int main()
{
  Mesh sm;
  CGAL::make_icosahedron(sm, Point(0, 0, 0), 1.0);
  CGAL::Subdivision_method_3::Loop_subdivision(
      sm, CGAL::parameters::number_of_iterations(3));
  std::cout << "input mesh: " << num_vertices(sm) << " vertices\n";

  auto pyr = cgal_wm::build_pyramid(sm, 20);
  const auto coarse = pyr.coarse_vertex_count();
  std::cout << "coarse level: " << coarse << " vertices\n";
  if (coarse != 20) return 1;

  // The watermark through the free functions, marking a copy in place.
  Mesh marked = sm;
  const auto embedded = cgal_wm::embed_watermark(marked, "key", cgal_wm::parameters::number_of_bits(60));
  const auto found = cgal_wm::detect_watermark(sm, marked, embedded.record, "key");
  std::cout << "watermark: " << embedded.record.bits << " bits, detected " << found.detected << "\n";
  return found.detected ? 0 : 1;
}
