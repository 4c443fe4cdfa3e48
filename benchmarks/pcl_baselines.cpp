#include "pcl_baselines.hpp"

#include <pcl/features/integral_image_normal.h>

#include <pcl/filters/extract_indices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <cmath>

namespace afford::bench {
namespace {

using Point = pcl::PointXYZRGBA;

pcl::PointCloud<pcl::Normal>::Ptr integral_normals(const pcl::PointCloud<Point>::ConstPtr& cloud) {
  pcl::IntegralImageNormalEstimation<Point, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
  ne.setMaxDepthChangeFactor(0.02f);
  ne.setNormalSmoothingSize(10.0f);
  ne.setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  ne.compute(*normals);
  return normals;
}

}  // namespace

BaselineResult pcl_organized_multi_plane(const cloud::Cloud& cloud) {
  pcl::PointCloud<Point>::ConstPtr input(new pcl::PointCloud<Point>(cloud.points));
  const auto normals = integral_normals(input);
  pcl::OrganizedMultiPlaneSegmentation<Point, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(200);  // the smallest primitive scored (200 points)
  mps.setAngularThreshold(3.0 * M_PI / 180.0);
  mps.setDistanceThreshold(0.02);
  mps.setInputNormals(normals);
  mps.setInputCloud(input);
  std::vector<pcl::PlanarRegion<Point>, Eigen::aligned_allocator<pcl::PlanarRegion<Point>>> regions;
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers, label_indices, boundary_indices;
  pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
  mps.segmentAndRefine(regions, coefficients, inliers, labels, label_indices, boundary_indices);
  BaselineResult r;
  r.planes = regions.size();
  r.segments = regions.size();
  return r;
}

BaselineResult pcl_region_growing_sac(const cloud::Cloud& cloud) {
  pcl::PointCloud<Point>::Ptr input(new pcl::PointCloud<Point>(cloud.points));
  const auto normals = integral_normals(input);
  pcl::search::Search<Point>::Ptr tree(new pcl::search::KdTree<Point>);
  pcl::RegionGrowing<Point, pcl::Normal> rg;
  rg.setMinClusterSize(200);
  rg.setMaxClusterSize(1000000);
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(30);
  rg.setInputCloud(input);
  rg.setInputNormals(normals);
  // Only points with a position and a normal (region growing and the kd-tree choke on NaN).
  pcl::IndicesPtr valid(new pcl::Indices);
  for (std::size_t i = 0; i < input->size(); ++i) {
    const auto& p = (*input)[i];
    const auto& n = (*normals)[i];
    if (std::isfinite(p.z) && std::isfinite(n.normal_x)) valid->push_back(int(i));
  }
  rg.setIndices(valid);
  rg.setSmoothnessThreshold(float(3.0 * M_PI / 180.0));
  rg.setCurvatureThreshold(1.0f);
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);
  BaselineResult r;
  r.segments = clusters.size();
  for (const auto& cluster : clusters) {
    pcl::PointIndices::Ptr indices(new pcl::PointIndices(cluster));
    pcl::SACSegmentation<Point> plane;
    plane.setModelType(pcl::SACMODEL_PLANE);
    plane.setMethodType(pcl::SAC_RANSAC);
    plane.setDistanceThreshold(0.01);
    plane.setMaxIterations(200);
    plane.setInputCloud(input);
    plane.setIndices(indices);
    pcl::ModelCoefficients coefficients;
    pcl::PointIndices plane_inliers;
    plane.segment(plane_inliers, coefficients);
    if (plane_inliers.indices.size() >= 0.8 * cluster.indices.size()) {
      ++r.planes;
      continue;
    }
    pcl::SACSegmentationFromNormals<Point, pcl::Normal> cylinder;
    cylinder.setModelType(pcl::SACMODEL_CYLINDER);
    cylinder.setMethodType(pcl::SAC_RANSAC);
    cylinder.setNormalDistanceWeight(0.1);
    cylinder.setDistanceThreshold(0.01);
    cylinder.setRadiusLimits(0.015, 0.15);
    cylinder.setMaxIterations(200);
    cylinder.setInputCloud(input);
    cylinder.setInputNormals(normals);
    cylinder.setIndices(indices);
    pcl::PointIndices cylinder_inliers;
    cylinder.segment(cylinder_inliers, coefficients);
    if (cylinder_inliers.indices.size() >= 0.6 * cluster.indices.size()) ++r.cylinders;
  }
  return r;
}

}  // namespace afford::bench
