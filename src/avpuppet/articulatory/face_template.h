// The rigid 3D face that the head pose is fitted with (head_pose.h: FitHeadPose): the 68 iBUG
// landmark vertices of the ICT FaceKit's neutral face (ICT-VGL/ICT-FaceKit, commit da5f95a,
// FaceXModel/vertex_indices.json; MIT licence, (c) 2020 USC Institute for Creative Technologies),
// as ../shared/data/avatars/ict-face/ict-face.glb holds them. avatar/face_template_data_test
// regenerates the table from the asset and fails when the two differ.
//
// One face for every speaker: its rigid shape, not its size or proportions, is what the pose
// needs. Its outer eye corners are 89.2 mm apart (kOuterCanthalWidthMm assumes 90).
#pragma once

#include <array>

#include "avpuppet/core/types.h"

namespace avp::articulatory {

struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

// The head frame of HeadPose: at rest (zero rotation) the camera's axes (x towards the image's
// right, which is the subject's left; y down; z away from the camera), millimetres, origin at the
// ICT avatar's neck pivot (GltfAvatar::neck_pivot(), about 90 mm behind the eyes at the height of
// the nose tip). With that origin pose_T is where the neck pivot is, and the avatar, which turns
// about the same pivot, puts its face where the speaker's is.
inline constexpr std::array<Point3, kLandmarkCount> kFaceTemplateMm = {{
    {-73.63, -40.68, -35.53},   // 0
    {-72.76, -18.82, -38.22},   // 1
    {-69.38, 0.70, -44.30},     // 2
    {-65.57, 19.65, -50.71},    // 3
    {-57.24, 40.95, -60.24},    // 4
    {-43.02, 58.16, -72.44},    // 5
    {-30.51, 65.21, -86.68},    // 6
    {-15.37, 68.67, -101.68},   // 7
    {0.00, 71.76, -103.29},     // 8
    {15.37, 68.67, -101.68},    // 9
    {30.51, 65.21, -86.68},     // 10
    {43.02, 58.16, -72.44},     // 11
    {57.24, 40.95, -60.24},     // 12
    {65.57, 19.65, -50.71},     // 13
    {69.38, 0.70, -44.30},      // 14
    {72.76, -18.82, -38.22},    // 15
    {73.63, -40.68, -35.53},    // 16
    {-58.15, -55.90, -78.07},   // 17
    {-49.33, -63.68, -88.86},   // 18
    {-37.93, -66.46, -97.24},   // 19
    {-24.15, -65.83, -103.78},  // 20
    {-11.72, -63.00, -106.25},  // 21
    {11.72, -63.00, -106.25},   // 22
    {24.15, -65.83, -103.78},   // 23
    {37.93, -66.46, -97.24},    // 24
    {49.33, -63.68, -88.86},    // 25
    {58.15, -55.90, -78.07},    // 26
    {0.00, -41.32, -106.31},    // 27
    {0.00, -30.26, -114.15},    // 28
    {0.00, -20.03, -122.03},    // 29
    {0.00, -7.97, -129.66},     // 30
    {-12.53, 7.53, -107.68},    // 31
    {-6.02, 7.46, -113.16},     // 32
    {0.00, 8.12, -114.62},      // 33
    {6.02, 7.46, -113.16},      // 34
    {12.53, 7.53, -107.68},     // 35
    {-44.59, -38.23, -85.00},   // 36
    {-38.69, -42.66, -92.59},   // 37
    {-27.81, -43.27, -94.28},   // 38
    {-18.44, -36.43, -90.92},   // 39
    {-27.29, -34.76, -93.11},   // 40
    {-38.56, -34.63, -91.25},   // 41
    {18.44, -36.44, -90.92},    // 42
    {27.81, -43.27, -94.28},    // 43
    {38.69, -42.66, -92.59},    // 44
    {44.59, -38.23, -85.00},    // 45
    {38.56, -34.63, -91.25},    // 46
    {27.29, -34.76, -93.11},    // 47
    {-25.35, 31.28, -100.84},   // 48
    {-17.02, 23.85, -111.18},   // 49
    {-7.28, 20.31, -116.26},    // 50
    {0.00, 20.91, -117.35},     // 51
    {7.28, 20.31, -116.26},     // 52
    {17.02, 23.85, -111.18},    // 53
    {25.35, 31.28, -100.84},    // 54
    {18.01, 36.65, -107.95},    // 55
    {10.34, 39.11, -112.85},    // 56
    {0.00, 39.86, -114.46},     // 57
    {-10.34, 39.11, -112.85},   // 58
    {-18.01, 36.65, -107.95},   // 59
    {-22.09, 30.99, -100.24},   // 60
    {-9.96, 29.05, -109.83},    // 61
    {0.00, 29.32, -111.78},     // 62
    {9.96, 29.05, -109.83},     // 63
    {22.09, 30.99, -100.24},    // 64
    {10.69, 29.88, -109.37},    // 65
    {0.00, 30.08, -111.49},     // 66
    {-10.69, 29.88, -109.37},   // 67
}};

}  // namespace avp::articulatory
