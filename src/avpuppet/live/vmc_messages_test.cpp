#include "avpuppet/live/vmc_messages.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace avp::live {
namespace {

using Matrix = std::array<std::array<double, 3>, 3>;
using B = Blendshape;

Matrix Multiply(const Matrix& a, const Matrix& b) {
  Matrix c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

// OpenFace's camera_from_head = Rx(rx) Ry(ry) Rz(rz), built as matrices.
Matrix CameraFromHead(const HeadMotion& h) {
  const double cx = std::cos(h.rx), sx = std::sin(h.rx), cy = std::cos(h.ry), sy = std::sin(h.ry),
               cz = std::cos(h.rz), sz = std::sin(h.rz);
  const Matrix rx{{{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}}};
  const Matrix ry{{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}}};
  const Matrix rz{{{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}}};
  return Multiply(Multiply(rx, ry), rz);
}

Matrix FromQuaternion(const Quaternion& q) {
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

// v rotated by q (Unity: q * v).
std::array<double, 3> Rotate(const Quaternion& q, std::array<double, 3> v) {
  const Matrix m = FromQuaternion(q);
  return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
          m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
          m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

constexpr std::array<double, 3> kForward{0, 0, 1}, kUp{0, 1, 0};

TEST(HeadInUnity, RestIsTheIdentity) {
  const UnityPose p = HeadInUnity({});
  EXPECT_DOUBLE_EQ(p.rotation.w, 1.0);
  EXPECT_DOUBLE_EQ(p.rotation.x, 0.0);
  EXPECT_DOUBLE_EQ(p.position.z, 0.0);
}

TEST(HeadInUnity, EachTurnGoesWhereTheSubjectTurns) {
  // A nod down (pose_Rx > 0): the face's forward tips down (Unity y < 0).
  EXPECT_LT(Rotate(HeadInUnity({.rx = 0.3}).rotation, kForward)[1], -0.2);
  // A turn to the subject's right (pose_Ry > 0): forward towards the avatar's right, +x.
  EXPECT_GT(Rotate(HeadInUnity({.ry = 0.3}).rotation, kForward)[0], 0.2);
  // Clockwise in the camera's picture (pose_Rz > 0): the top of the head goes to the image's
  // right, which is the subject's left, Unity -x.
  EXPECT_LT(Rotate(HeadInUnity({.rz = 0.3}).rotation, kUp)[0], -0.2);
}

TEST(HeadInUnity, TheQuaternionIsTheCameraRotation) {
  for (const HeadMotion h :
       {HeadMotion{0.2, -0.4, 0.1}, HeadMotion{-0.5, 0.3, -0.7}, HeadMotion{1.2, 2.5, -2.9}}) {
    const Quaternion q = HeadInUnity(h).rotation;
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
    EXPECT_GE(q.w, 0.0);
    const Matrix want = CameraFromHead(h), got = FromQuaternion(q);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[i][j], want[i][j], 1e-12) << i << j;
  }
}

TEST(HeadInUnity, PositionInMetresWithTheAxesReversed) {
  const UnityPose p = HeadInUnity({.tx = 10, .ty = -20, .tz = 30});
  EXPECT_DOUBLE_EQ(p.position.x, -0.010);  // to the image's right = the subject's left
  EXPECT_DOUBLE_EQ(p.position.y, 0.020);   // image up = Unity up
  EXPECT_DOUBLE_EQ(p.position.z, -0.030);  // away from the camera = the avatar's back
}

TEST(VrmPresetsOf, ShutLipsSayNoVowel) {
  FaceState s;
  s[B::kJawOpen] = 0.4;
  s[B::kMouthClose] = 0.4;
  const VrmPresets p = VrmPresetsOf(s);
  EXPECT_DOUBLE_EQ(p.a + p.i + p.u + p.e + p.o, 0.0);
}

TEST(VrmPresetsOf, OpenJawIsARoundedLipsOAndUBlinksCopied) {
  FaceState s;
  s[B::kJawOpen] = 0.8;
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).a, 0.8);
  s[B::kMouthPucker] = 1.0;
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).o, 0.8);
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).a, 0.0);
  s[B::kJawOpen] = 0.0;
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).u, 1.0);
  s[B::kEyeBlinkLeft] = 0.7;
  s[B::kEyeBlinkRight] = 0.2;
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).blink_l, 0.7);
  EXPECT_DOUBLE_EQ(VrmPresetsOf(s).blink_r, 0.2);
}

TEST(VrmPresetsOf, VowelsNeverAddUpPastOne) {
  for (double open : {0.0, 0.3, 1.0})
    for (double pucker : {0.0, 0.5, 1.0})
      for (double stretch : {0.0, 0.4, 1.0}) {
        FaceState s;
        s[B::kJawOpen] = open;
        s[B::kMouthPucker] = pucker;
        s[B::kMouthStretchLeft] = s[B::kMouthStretchRight] = stretch;
        const VrmPresets p = VrmPresetsOf(s);
        EXPECT_LE(p.a + p.i + p.u + p.e + p.o, 1.0 + 1e-12);
        for (double v : {p.a, p.i, p.u, p.e, p.o}) EXPECT_GE(v, 0.0);
      }
}

TEST(VmcMessages, OneFrameInTheProtocolsOrder) {
  FaceState s;
  s[B::kEyeBlinkLeft] = 0.25;
  s[B::kJawOpen] = 1.5;  // clamped to 1
  const std::vector<OscMessage> m = VmcMessages(s, 1.25);
  ASSERT_EQ(m.size(), std::size_t(kVmcMessagesPerFrame));
  EXPECT_EQ(m[0].address, "/VMC/Ext/Blend/Val");
  EXPECT_EQ(std::get<std::string>(m[0].args[0]), "BrowDownLeft");
  EXPECT_EQ(std::get<std::string>(m[8].args[0]), "EyeBlinkLeft");
  EXPECT_FLOAT_EQ(std::get<float>(m[8].args[1]), 0.25f);
  EXPECT_FLOAT_EQ(std::get<float>(m[static_cast<int>(B::kJawOpen)].args[1]), 1.0f);
  EXPECT_EQ(std::get<std::string>(m[52].args[0]), "A");
  EXPECT_EQ(std::get<std::string>(m[58].args[0]), "Blink_R");
  EXPECT_EQ(m[59].address, "/VMC/Ext/Blend/Apply");
  EXPECT_TRUE(m[59].args.empty());
  EXPECT_EQ(m[60].address, "/VMC/Ext/Bone/Pos");
  ASSERT_EQ(m[60].args.size(), 8u);
  EXPECT_EQ(std::get<std::string>(m[60].args[0]), "Head");
  EXPECT_FLOAT_EQ(std::get<float>(m[60].args[7]), 1.0f);  // qw at rest
  EXPECT_EQ(m[61].address, "/VMC/Ext/OK");
  EXPECT_EQ(std::get<int>(m[61].args[0]), 1);
  EXPECT_EQ(m[62].address, "/VMC/Ext/T");
  EXPECT_FLOAT_EQ(std::get<float>(m[62].args[0]), 1.25f);
}

TEST(PlainOscMessages, EveryValueInOurNamesAndUnits) {
  FaceState s;
  s[B::kJawOpen] = 0.5;
  s.head = {0.1, 0.2, 0.3, 4, 5, 6};
  s.right_eye.pitch = -0.25;
  s.tongue.tth = 1.5;
  const std::vector<OscMessage> m = PlainOscMessages(s, 2.0);
  ASSERT_EQ(m.size(), std::size_t(kPlainOscMessagesPerFrame));
  const OscMessage& jaw = m[static_cast<int>(B::kJawOpen)];
  EXPECT_EQ(jaw.address, "/avp/blend");
  EXPECT_EQ(std::get<std::string>(jaw.args[0]), "jawOpen");
  EXPECT_FLOAT_EQ(std::get<float>(jaw.args[1]), 0.5f);
  EXPECT_EQ(m[52].address, "/avp/head");
  EXPECT_FLOAT_EQ(std::get<float>(m[52].args[1]), 0.2f);  // yaw, as pose_Ry
  EXPECT_FLOAT_EQ(std::get<float>(m[52].args[5]), 6.0f);  // z, mm
  EXPECT_FLOAT_EQ(std::get<float>(m[53].args[3]), -0.25f);
  EXPECT_FLOAT_EQ(std::get<float>(m[54].args[4]), 1.5f);
  EXPECT_EQ(m[55].address, "/avp/time");
  EXPECT_FLOAT_EQ(std::get<float>(m[55].args[0]), 2.0f);
}

}  // namespace
}  // namespace avp::live
