// The matrix plot of a real descriptor matrix: cell colours, member labels, colour bar, the lower
// triangle for a symmetric matrix, missing cells, and average-linkage clustering checked
// against SciPy.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>

#include "nodes/error.hpp"
#include "render/clustering.hpp"
#include "render/colour_ramp.hpp"
#include "render/matrix_csv.hpp"
#include "render/matrix_plot.hpp"
#include "render/png_io.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using namespace surfdiff::render;

namespace {

// G (Å) over five zinc fingers of ../shared/data/zinc_fingers, from 25 real runs of
//   surfdiff pair zinc_fingers/S.pdb zinc_fingers/T.pdb -o DIR --spacing 1.0 --potential none
// (row S = source, column T = target; values from DIR/result.json "descriptors"."G").
const char* kZincFingerG =
    ",1zaa1,1zaa2,1zaa3,2drp1,1sp1\n"
    "1zaa1,0.0000,0.9187,1.0237,1.7872,1.7685\n"
    "1zaa2,1.1048,0.0000,0.9946,3.1023,1.8659\n"
    "1zaa3,1.4168,1.1877,0.0000,1.8101,1.7180\n"
    "2drp1,1.9742,2.2448,1.6193,0.0000,1.7188\n"
    "1sp1,1.6187,1.5295,1.2486,1.7154,0.0000\n";

std::string write_csv(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  test::write_file(path, text);
  return path;
}

// The same matrix symmetrised, (M + Mᵀ)/2, as the ensemble writes for clustering.
std::string symmetric_csv(const DescriptorMatrix& m) {
  const std::vector<double> s = symmetrised(m);
  std::ostringstream out;
  out.precision(10);
  for (const std::string& l : m.labels) out << "," << l;
  out << "\n";
  for (std::size_t i = 0; i < m.size(); ++i) {
    out << m.labels[i];
    for (std::size_t j = 0; j < m.size(); ++j) out << "," << s[i * m.size() + j];
    out << "\n";
  }
  return out.str();
}

Rgba centre_of(const MatrixPlot& p, std::size_t i, std::size_t j) {
  const auto r = p.layout.cell_rect(i, j);
  return p.image.at((r[0] + r[2]) / 2, (r[1] + r[3]) / 2);
}

bool dark(const Rgba& c) { return c.r < 100 && c.g < 100 && c.b < 100; }

int ink(const Image& im, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(im.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(im.width, x1); ++x) n += dark(im.at(x, y));
  return n;
}

const Rgba kWhite{255, 255, 255, 255};

}  // namespace

TEST(MatrixCsv, ReadsLabelsValuesAndMissingCells) {
  const std::string dir = test::scratch_dir("matrix_csv");
  const DescriptorMatrix m = read_matrix_csv(write_csv(dir, "G.csv", kZincFingerG));
  EXPECT_EQ(m.name, "G");
  EXPECT_EQ(descriptor_units(m.name), "A");
  EXPECT_EQ(descriptor_units("D_phi"), "kT/e");
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m.labels[3], "2drp1");
  EXPECT_DOUBLE_EQ(m.at(1, 3), 3.1023);
  EXPECT_DOUBLE_EQ(m.at(3, 1), 2.2448);
  EXPECT_FALSE(is_symmetric(m, 1e-3));
  EXPECT_TRUE(is_symmetric(m, 0.5));  // |M_ij − M_ji| ≤ 0.86 ≤ 0.5 · 3.1
  const DescriptorMatrix gap = read_matrix_csv(
      write_csv(dir, "D_phi.csv", ",\",a\",b\r\n\",a\",0,\r\nb,0.5,0\r\n"));  // quoted label, CRLF, empty cell
  EXPECT_EQ(gap.labels[0], ",a");
  EXPECT_TRUE(std::isnan(gap.at(0, 1)));
  EXPECT_FALSE(is_symmetric(gap, 1));  // one side of a pair missing
  EXPECT_DOUBLE_EQ(symmetrised(gap)[1], 0.5);  // taken from its mirror
  for (const char* bad : {",a,b\na,0,1\n", ",a,b\na,0,1\nc,1,0\n", ",a,b\na,0,x\nb,1,0\n", ",a,b\na,0,1,2\nb,1,0\n", ""}) {
    const std::string path = write_csv(dir, "bad.csv", bad);
    try {
      read_matrix_csv(path);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_matrix_csv(dir + "/missing.csv"), InputError);
}

TEST(MatrixPlot, RealAsymmetricMatrixColoursLabelsAndColourBar) {
  const std::string dir = test::scratch_dir("matrix_plot_real");
  const DescriptorMatrix m = read_matrix_csv(write_csv(dir, "G.csv", kZincFingerG));
  MatrixPlotOptions o;
  o.cell = 40;
  const MatrixPlot p = plot_matrix(m, o);
  const MatrixPlotLayout& L = p.layout;
  EXPECT_FALSE(p.symmetric);
  EXPECT_FALSE(L.lower_only);
  EXPECT_DOUBLE_EQ(p.min, 0);
  EXPECT_DOUBLE_EQ(p.max, 3.1023);
  // Size: the grid, its labels and the colour bar fit, with margins.
  EXPECT_GE(p.image.width, L.grid_x + 5 * 40 + 60);
  EXPECT_GE(p.image.height, L.grid_y + 5 * 40 + 30);
  EXPECT_LE(p.image.width, 700);
  EXPECT_LE(p.image.height, 500);
  // Every cell, the upper triangle too, in the saturation ramp over [0, max].
  SaturationRamp ramp;
  ramp.min = 0, ramp.max = 3.1023f;
  for (std::size_t i = 0; i < 5; ++i)
    for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(centre_of(p, i, j), to_rgba(ramp(float(m.at(i, j))))) << i << j;
  EXPECT_EQ(centre_of(p, 1, 3), (Rgba{255, 0, 0, 255}));  // the largest G
  EXPECT_EQ(centre_of(p, 2, 2), kWhite);                  // the diagonal
  // Member labels: ink left of every row and under every column.
  for (std::size_t k = 0; k < 5; ++k) {
    const int y = L.grid_y + int(k) * L.cell, x = L.grid_x + int(k) * L.cell;
    EXPECT_GT(ink(p.image, 0, y, L.grid_x - 1, y + L.cell), 25) << "row label " << k;
    EXPECT_GT(ink(p.image, x, L.grid_y + 5 * L.cell + 2, x + L.cell, p.image.height), 25) << "column label " << k;
  }
  // The colour bar: right of the grid, pure red at its top, white at its bottom, with tick text.
  const int bx = L.grid_x + 5 * L.cell + 3 * 12 + 8;
  EXPECT_EQ(p.image.at(bx, L.grid_y), (Rgba{255, 0, 0, 255}));
  EXPECT_EQ(p.image.at(bx, L.grid_y + 5 * L.cell - 1), kWhite);
  EXPECT_GT(to_hsv(to_colour(p.image.at(bx, L.grid_y + 100))).s, 0.3f);
  EXPECT_GT(ink(p.image, bx + 16, L.grid_y - 4, p.image.width, L.grid_y + 5 * L.cell + 4), 25);  // 0 1 2 3
  EXPECT_GT(ink(p.image, 0, 0, p.image.width, L.grid_y - 4), 60);  // the title with its units
  // Picking: the pixel in cell (1, 3) gives members 1 and 3.
  const auto r = L.cell_rect(1, 3);
  std::size_t i = 9, j = 9;
  ASSERT_TRUE(L.cell_at(r[0] + 3, r[1] + 3, &i, &j));
  EXPECT_EQ(i, 1u);
  EXPECT_EQ(j, 3u);
  EXPECT_FALSE(L.cell_at(L.grid_x - 2, r[1], &i, &j));
}

TEST(MatrixPlot, SymmetricMatrixShowsOnlyTheLowerTriangleAndMissingCellsAreGrey) {
  const std::string dir = test::scratch_dir("matrix_plot_symmetric");
  const DescriptorMatrix m = read_matrix_csv(write_csv(dir, "G.csv", kZincFingerG));
  const DescriptorMatrix s = read_matrix_csv(write_csv(dir, "G_sym.csv", symmetric_csv(m)));
  MatrixPlotOptions o;
  o.cell = 32;
  const MatrixPlot p = plot_matrix(s, o);
  EXPECT_TRUE(p.symmetric);
  EXPECT_TRUE(p.layout.lower_only);
  for (std::size_t i = 0; i < 5; ++i)
    for (std::size_t j = 0; j < 5; ++j) {
      const Rgba c = centre_of(p, i, j);
      if (j > i) {
        EXPECT_EQ(c, kWhite) << i << j;  // blank upper triangle
        std::size_t a, b;
        const auto r = p.layout.cell_rect(i, j);
        EXPECT_FALSE(p.layout.cell_at(r[0] + 2, r[1] + 2, &a, &b));
      } else if (i != j) {
        EXPECT_GT(to_hsv(to_colour(c)).s, 0.2f) << i << j;
      }
    }
  // A failed pair: an empty cell is drawn grey and makes the matrix asymmetric (full view).
  std::string text = symmetric_csv(m);
  const std::size_t row2 = text.find("\n1zaa2,") + 1;
  const std::size_t c1 = text.find(',', row2 + 6);  // the cell after 1zaa2 -> 1zaa1
  text.erase(row2 + 6, c1 - (row2 + 6));
  const MatrixPlot q = plot_matrix(read_matrix_csv(write_csv(dir, "G_gap.csv", text)), o);
  EXPECT_FALSE(q.symmetric);
  const auto gap = q.layout.cell_rect(1, 0);
  EXPECT_EQ(q.image.at(gap[0] + 2, (gap[1] + gap[3]) / 2), (Rgba{215, 215, 215, 255}));  // off its cross
  EXPECT_EQ(centre_of(q, 0, 1), centre_of(p, 1, 0));  // its mirror is present
}

TEST(Clustering, AverageLinkageMatchesSciPy) {
  const std::string dir = test::scratch_dir("matrix_clustering");
  const DescriptorMatrix m = read_matrix_csv(write_csv(dir, "G.csv", kZincFingerG));
  const std::vector<double> d = symmetrised(m);
  const Dendrogram tree = average_linkage(d, 5);
  ASSERT_EQ(tree.merges.size(), 4u);
  ASSERT_EQ(tree.leaf_order.size(), 5u);
  // SciPy's linkage(method='average') on the same condensed matrix is the reference.
  const std::string script = dir + "/linkage.py";
  test::write_file(script,
                   "import numpy as np\nfrom scipy.cluster.hierarchy import linkage, leaves_list\n"
                   "from scipy.spatial.distance import squareform\nimport sys\n"
                   "rows = [l.split(',') for l in open(sys.argv[1]).read().split('\\n')[1:] if l]\n"
                   "M = np.array([[float(v) for v in r[1:]] for r in rows])\n"
                   "S = (M + M.T) / 2\nnp.fill_diagonal(S, 0)\n"
                   "Z = linkage(squareform(S, checks=False), method='average')\n"
                   "for z in Z: print('%d %d %.12f %d' % (z[0], z[1], z[2], z[3]))\n"
                   "print(' '.join(str(x) for x in leaves_list(Z)))\n");
  const auto r = test::run({test::python3(), script, dir + "/G.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream in(r.out);
  // Cluster ids follow SciPy's convention, so merges compare one to one.
  for (const Merge& mg : tree.merges) {
    int a, b, size;
    double h;
    in >> a >> b >> h >> size;
    EXPECT_EQ(std::min(a, b), mg.a);
    EXPECT_EQ(std::max(a, b), mg.b);
    EXPECT_NEAR(h, mg.height, 1e-9);
    EXPECT_EQ(size, mg.size);
  }
  for (int leaf : tree.leaf_order) {
    int want = -1;
    in >> want;
    EXPECT_EQ(leaf, want);
  }
  // The first merge is the closest pair: 1zaa1 and 1zaa2 at (0.9187 + 1.1048) / 2.
  EXPECT_EQ(tree.merges[0].a, 0);
  EXPECT_EQ(tree.merges[0].b, 1);
  EXPECT_NEAR(tree.merges[0].height, (0.9187 + 1.1048) / 2, 1e-12);
  EXPECT_THROW(average_linkage({0, std::nan(""), std::nan(""), 0}, 2), std::invalid_argument);
}

TEST(MatrixPlot, ClusteredOrderAndDendrogram) {
  const std::string dir = test::scratch_dir("matrix_plot_cluster");
  const DescriptorMatrix m = read_matrix_csv(write_csv(dir, "G.csv", kZincFingerG));
  MatrixPlotOptions o;
  o.cell = 40;
  o.cluster = true;
  const MatrixPlot p = plot_matrix(m, o);
  ASSERT_TRUE(p.dendrogram.has_value());
  EXPECT_EQ(p.layout.order, p.dendrogram->leaf_order);
  SaturationRamp ramp;
  ramp.min = 0, ramp.max = 3.1023f;
  // Display position (r, c) shows members (order[r], order[c]).
  for (std::size_t r = 0; r < 5; ++r)
    for (std::size_t c = 0; c < 5; ++c) {
      const int x = p.layout.grid_x + int(c) * 40 + 20, y = p.layout.grid_y + int(r) * 40 + 20;
      const double v = m.at(std::size_t(p.layout.order[r]), std::size_t(p.layout.order[c]));
      EXPECT_EQ(p.image.at(x, y), to_rgba(ramp(float(v))));
    }
  // The dendrogram's lines left of the row labels, spanning the rows.
  const int left_ink = ink(p.image, 0, p.layout.grid_y, 12 + 60, p.layout.grid_y + 5 * 40);
  EXPECT_GT(left_ink, 100);
  o.cluster = false;
  const MatrixPlot plain = plot_matrix(m, o);
  EXPECT_EQ(ink(plain.image, 0, plain.layout.grid_y, 12, plain.layout.grid_y + 5 * 40), 0);
}

TEST(MatrixPlot, CommandLine) {
  const std::string dir = test::scratch_dir("matrix_plot_cli");
  const std::string csv = write_csv(dir, "G.csv", kZincFingerG);
  auto r = test::run({test::surfdiff_binary(), "plot", csv, "-o", dir + "/G.png", "--cluster", "--cell", "40"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  MatrixPlotOptions o;
  o.cell = 40;
  o.cluster = true;
  const Image expect = plot_matrix(read_matrix_csv(csv), o).image;
  const Image got = read_png(dir + "/G.png");
  EXPECT_EQ(got.width, expect.width);
  EXPECT_EQ(got.height, expect.height);
  EXPECT_EQ(got.pixels, expect.pixels);
  r = test::run({test::surfdiff_binary(), "plot", write_csv(dir, "broken.csv", ",a,b\na,0,1\n"), "-o", dir + "/b.png"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("broken.csv"), std::string::npos) << r.out;
  r = test::run({test::surfdiff_binary(), "plot", csv, "-o", dir + "/c.png", "--range", "2,1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--range"), std::string::npos) << r.out;
  EXPECT_FALSE(test::file_exists(dir + "/b.png"));
}
