// PointCloud2 layout <-> PCL for the layouts found in the wild, and the rejection of broken ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"

using namespace afford::cloud;

namespace {

constexpr std::uint8_t F32 = 7, F64 = 8, U32 = 6, U16 = 4, U8 = 2;

template <class T>
void put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

// A cloud of width x height points where `fill(i, point)` writes point i's bytes.
CloudMessage make(std::vector<FieldDescription> fields, std::uint32_t point_step, std::uint32_t width,
                  std::uint32_t height, std::uint32_t row_padding,
                  const std::function<void(std::size_t, std::uint8_t*)>& fill) {
  CloudMessage m;
  m.frame_id = "camera";
  m.fields = std::move(fields);
  m.point_step = point_step;
  m.width = width;
  m.height = height;
  m.row_step = width * point_step + row_padding;
  m.data.assign(std::size_t(m.row_step) * height, 0xAB);  // padding bytes are garbage
  for (std::uint32_t r = 0; r < height; ++r) {
    for (std::uint32_t c = 0; c < width; ++c) {
      fill(std::size_t(r) * width + c,
           m.data.data() + std::size_t(r) * m.row_step + std::size_t(c) * point_step);
    }
  }
  return m;
}

float coordinate(std::size_t i, int axis) { return 0.25f * float(i) + float(axis); }

std::string error_of(const CloudMessage& m) {
  try {
    decode(m);
  } catch (const afford::InvalidInput& e) {
    return e.what();
  }
  return "";
}

CloudMessage plain_xyz(std::uint32_t width = 4, std::uint32_t height = 1) {
  return make({{"x", 0, F32, 1}, {"y", 4, F32, 1}, {"z", 8, F32, 1}}, 12, width, height, 0,
              [](std::size_t i, std::uint8_t* p) {
                for (int a = 0; a < 3; ++a) put(p + 4 * a, coordinate(i, a));
              });
}

}  // namespace

TEST(Cloud, DecodesPlainXyz) {
  const Cloud c = decode(plain_xyz());
  ASSERT_EQ(c.points.size(), 4u);
  EXPECT_FALSE(c.has_color);
  EXPECT_FLOAT_EQ(c.points[3].x, coordinate(3, 0));
  EXPECT_FLOAT_EQ(c.points[3].z, coordinate(3, 2));
  EXPECT_EQ(c.points[3].rgba, 0xFFFFFFFFu);
  EXPECT_TRUE(c.extras.empty());
}

TEST(Cloud, DecodesPclXyzRgbWithPaddingAndOrganizedRowPadding) {
  // pcl::PointXYZRGB as ROS publishes it: x y z at 0 4 8, 4 bytes padding, rgb (FLOAT32) at 16,
  // point_step 32; and rows padded by 8 bytes.
  const CloudMessage m =
      make({{"x", 0, F32, 1}, {"y", 4, F32, 1}, {"z", 8, F32, 1}, {"rgb", 16, F32, 1}}, 32, 3, 2, 8,
           [](std::size_t i, std::uint8_t* p) {
             for (int a = 0; a < 3; ++a) put(p + 4 * a, coordinate(i, a));
             put<std::uint32_t>(p + 16, 0x00102030u + std::uint32_t(i));  // r=0x10 g=0x20 b=0x30+i
           });
  const Cloud c = decode(m);
  ASSERT_EQ(c.points.width, 3u);
  ASSERT_EQ(c.points.height, 2u);
  EXPECT_TRUE(c.has_color);
  const auto& p = c.points.at(2, 1);  // point 5
  EXPECT_FLOAT_EQ(p.y, coordinate(5, 1));
  EXPECT_EQ(p.r, 0x10);
  EXPECT_EQ(p.g, 0x20);
  EXPECT_EQ(p.b, 0x35);
  EXPECT_EQ(p.a, 255);  // rgb carries no alpha
}

TEST(Cloud, DecodesMosdLayoutWithLabelFirstAndUint32Rgba) {
  // mOSD PCD: label x y z rgba (U F F F U).
  const CloudMessage m = make(
      {{"label", 0, U32, 1}, {"x", 4, F32, 1}, {"y", 8, F32, 1}, {"z", 12, F32, 1}, {"rgba", 16, U32, 1}}, 20,
      5, 1, 0, [](std::size_t i, std::uint8_t* p) {
        put<std::uint32_t>(p, 20 + std::uint32_t(i));
        for (int a = 0; a < 3; ++a) put(p + 4 + 4 * a, coordinate(i, a));
        put<std::uint32_t>(p + 16, 0x80FF0000u);
      });
  const Cloud c = decode(m);
  const ExtraChannel* label = c.find_extra("label");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->datatype, U32);
  EXPECT_DOUBLE_EQ(label->values[4], 24.0);
  EXPECT_EQ(c.points[0].a, 0x80);
  EXPECT_EQ(c.points[0].r, 0xFF);
}

TEST(Cloud, DecodesFloat64AndLidarStyleExtraFields) {
  // x y z as FLOAT64, then intensity (F32), ring (U16), a 2-element field (U8 x 2).
  const CloudMessage m = make({{"x", 0, F64, 1},
                               {"y", 8, F64, 1},
                               {"z", 16, F64, 1},
                               {"intensity", 24, F32, 1},
                               {"ring", 28, U16, 1},
                               {"flags", 30, U8, 2}},
                              32, 3, 1, 0, [](std::size_t i, std::uint8_t* p) {
                                for (int a = 0; a < 3; ++a) put<double>(p + 8 * a, coordinate(i, a));
                                put<float>(p + 24, 0.5f * float(i));
                                put<std::uint16_t>(p + 28, std::uint16_t(100 + i));
                                p[30] = std::uint8_t(i);
                                p[31] = 7;
                              });
  const Cloud c = decode(m);
  EXPECT_FLOAT_EQ(c.points[2].x, coordinate(2, 0));
  ASSERT_EQ(c.extras.size(), 3u);
  EXPECT_DOUBLE_EQ(c.find_extra("ring")->values[2], 102.0);
  EXPECT_DOUBLE_EQ(c.find_extra("intensity")->values[1], 0.5);
  EXPECT_EQ(c.find_extra("flags")->count, 2u);
  EXPECT_DOUBLE_EQ(c.find_extra("flags")->values[2 * 2 + 1], 7.0);
}

TEST(Cloud, NanPointsMakeTheCloudNotDense) {
  CloudMessage m = plain_xyz();
  m.is_dense = true;  // a lying header
  put(m.data.data() + 12 + 8, std::nanf(""));
  const Cloud c = decode(m);
  EXPECT_FALSE(c.points.is_dense);
  EXPECT_EQ(c.finite_count(), 3u);
}

TEST(Cloud, EmptyCloudDecodesToNoPoints) {
  CloudMessage m = plain_xyz(0, 0);
  EXPECT_EQ(decode(m).points.size(), 0u);
}

TEST(Cloud, RejectsBrokenLayoutsNamingTheFault) {
  CloudMessage m = plain_xyz();
  m.is_bigendian = true;
  EXPECT_NE(error_of(m).find("big-endian"), std::string::npos);

  // Width 0 with a huge height: every size agrees (0 bytes), and decoding looped over 4 billion
  // empty rows (a regression of fuzz_point_cloud2).
  m = plain_xyz(0, 0);
  m.height = 4000000000u;
  m.row_step = 0;
  m.data.clear();
  EXPECT_NE(error_of(m).find("an empty cloud has width 0 and height 0 or 1"), std::string::npos)
      << error_of(m);

  m = plain_xyz();
  m.point_step = 10;
  m.row_step = 40;
  m.data.resize(40);
  EXPECT_NE(error_of(m).find("point_step 10 is smaller than field 'z'"), std::string::npos) << error_of(m);

  m = plain_xyz();
  m.row_step = 40;
  EXPECT_NE(error_of(m).find("row_step 40 is smaller than width * point_step = 48"), std::string::npos);

  m = plain_xyz();
  m.data.pop_back();
  EXPECT_NE(error_of(m).find("data holds 47 bytes; row_step * height = 48"), std::string::npos);

  m = plain_xyz();
  m.height = 2;  // header promises twice the data
  EXPECT_NE(error_of(m).find("row_step * height = 96"), std::string::npos);

  m = plain_xyz();
  m.fields[1].datatype = 9;
  EXPECT_NE(error_of(m).find("field 'y' has unknown datatype 9"), std::string::npos);

  m = plain_xyz();
  m.fields.pop_back();
  EXPECT_NE(error_of(m).find("has no field 'z'"), std::string::npos);

  m = plain_xyz();
  m.fields[0].datatype = U8;
  EXPECT_NE(error_of(m).find("field 'x' has datatype UINT8"), std::string::npos);

  m = plain_xyz();
  m.fields.push_back({"x", 0, F32, 1});
  EXPECT_NE(error_of(m).find("'x' appears twice"), std::string::npos);

  m = plain_xyz();
  m.fields.push_back({"rgb", 8, U16, 1});
  m.fields[2] = {"z", 8, F32, 1};
  EXPECT_NE(error_of(m).find("colour field 'rgb' has datatype UINT16"), std::string::npos);
}

// What decoding allocates stays proportional to the sample: every field is decoded for every
// point, so a small cloud with many fields that share one offset asked for gigabytes.
TEST(Cloud, RefusesFieldListsThatWouldOutgrowTheSample) {
  CloudMessage m = plain_xyz();
  for (int k = 0; k < 20000; ++k) m.fields.push_back({"f" + std::to_string(k), 11, U8, 1});
  EXPECT_NE(error_of(m).find("20003 fields; at most 64 are accepted"), std::string::npos) << error_of(m);

  m = plain_xyz();
  for (int k = 0; k < 20; ++k) m.fields.push_back({"f" + std::to_string(k), 11, U8, 1});
  EXPECT_NE(error_of(m).find("the fields hold 23 values per point in a point_step of 12 bytes"),
            std::string::npos)
      << error_of(m);

  // Within the limits: 9 one-byte extras beside x, y, z in a 24-byte point decode.
  m = make({{"x", 0, F32, 1}, {"y", 4, F32, 1}, {"z", 8, F32, 1}}, 24, 4, 1, 0,
           [](std::size_t i, std::uint8_t* p) {
             for (int a = 0; a < 3; ++a) put(p + 4 * a, coordinate(i, a));
           });
  for (int k = 0; k < 9; ++k) m.fields.push_back({"e" + std::to_string(k), std::uint32_t(12 + k), U8, 1});
  EXPECT_EQ(error_of(m), "");

  // Names are printable and bounded; the frame id a message quotes is cut and escaped.
  m = plain_xyz();
  m.fields.push_back({"bad\nname", 11, U8, 1});
  EXPECT_NE(error_of(m).find("field name 'bad\\nname' is not 1..64 letters"), std::string::npos)
      << error_of(m);
  m = plain_xyz();
  m.frame_id = std::string(1 << 20, 'f') + "\x1b[31m";
  m.is_bigendian = true;
  const std::string e = error_of(m);
  EXPECT_LT(e.size(), 300u);
  EXPECT_NE(e.find("...(+"), std::string::npos) << e;
}

TEST(Cloud, EncodeDecodeRoundTripKeepsPointsColoursExtrasAndNan) {
  Cloud c;
  c.frame_id = "camera_optical";
  c.stamp_sec = 12;
  c.stamp_nanosec = 345;
  c.has_color = true;
  c.points.resize(6);
  c.points.width = 3;
  c.points.height = 2;
  for (std::size_t i = 0; i < 6; ++i) {
    c.points[i].x = coordinate(i, 0);
    c.points[i].y = coordinate(i, 1);
    c.points[i].z = i == 4 ? std::nanf("") : coordinate(i, 2);
    c.points[i].rgba = 0xFF000000u | std::uint32_t(i * 0x010203);
  }
  c.extras.push_back({"label", U32, 1, {0, 10, 20, 4294967295.0, 31, 42}});
  c.extras.push_back({"ring", U16, 1, {1, 2, 3, 4, 5, 65535}});
  const CloudMessage m = encode(c);
  EXPECT_FALSE(m.is_dense);
  EXPECT_EQ(m.point_step % 4, 0u);
  const Cloud d = decode(m);
  EXPECT_EQ(d.frame_id, c.frame_id);
  EXPECT_EQ(d.stamp_nanosec, 345u);
  ASSERT_EQ(d.points.size(), 6u);
  EXPECT_EQ(d.points.height, 2u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_FLOAT_EQ(d.points[i].x, c.points[i].x);
    EXPECT_EQ(d.points[i].rgba, c.points[i].rgba);
    if (i == 4) {
      EXPECT_TRUE(std::isnan(d.points[i].z));
    }
  }
  EXPECT_EQ(d.find_extra("label")->values, c.extras[0].values);
  EXPECT_EQ(d.find_extra("ring")->values, c.extras[1].values);
}

TEST(Cloud, DecodeReusesBuffers) {
  Cloud c;
  decode(plain_xyz(100, 1), c);
  const auto* data = c.points.points.data();
  decode(plain_xyz(50, 1), c);
  EXPECT_EQ(c.points.points.data(), data);  // shrinking keeps the allocation (style rule 10)
  EXPECT_EQ(c.points.size(), 50u);
}
