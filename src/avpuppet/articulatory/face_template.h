// The rigid 3D face that the head pose is fitted with (head_pose.h: FitHeadPose): the 68 iBUG
// landmark vertices of the ICT FaceKit's neutral face (ICT-VGL/ICT-FaceKit, commit da5f95a,
// FaceXModel/vertex_indices.json; MIT licence, (c) 2020 USC Institute for Creative Technologies,
// as ../shared/data/avatars/ict-face/ict-face.glb holds them), each moved within its depth plane
// to where our tracker (dlib's 68-point ERT) puts that landmark on the frontal render of the
// face: the asset's vertex for, say, the nose tip is not quite where the tracker's annotators put
// theirs, and on the raw vertices the frontal render read 3 degrees of pitch. The eye corners and
// the nose ridge moved at most 2 mm, the nostrils 4, the brows 7 and the jaw line 8.5.
// puppet/head_pose_data_test (FaceTemplate) regenerates the table and fails when it differs.
//
// One face for every speaker: its rigid shape, not its size or proportions, is what the pose
// needs. Its outer eye corners are 89 mm apart (kOuterCanthalWidthMm assumes 90).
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
    {-75.30, -36.55, -35.53},   // 0
    {-72.30, -16.99, -38.22},   // 1
    {-68.14, 1.88, -44.30},     // 2
    {-64.42, 20.66, -50.71},    // 3
    {-58.59, 38.00, -60.24},    // 4
    {-47.68, 51.87, -72.44},    // 5
    {-33.84, 62.65, -86.68},    // 6
    {-17.71, 69.93, -101.68},   // 7
    {0.35, 72.72, -103.29},     // 8
    {18.30, 69.72, -101.68},    // 9
    {34.62, 62.12, -86.68},     // 10
    {48.81, 51.53, -72.44},     // 11
    {59.53, 37.45, -60.24},     // 12
    {65.64, 20.00, -50.71},     // 13
    {69.03, 1.11, -44.30},      // 14
    {72.78, -17.85, -38.22},    // 15
    {75.78, -37.76, -35.53},    // 16
    {-58.83, -49.40, -78.07},   // 17
    {-49.07, -57.37, -88.86},   // 18
    {-36.23, -60.20, -97.24},   // 19
    {-23.11, -59.78, -103.78},  // 20
    {-11.25, -56.00, -106.25},  // 21
    {10.87, -56.35, -106.25},   // 22
    {23.40, -60.66, -103.78},   // 23
    {36.96, -61.44, -97.24},    // 24
    {50.15, -58.46, -88.86},    // 25
    {59.77, -50.25, -78.07},    // 26
    {0.10, -42.37, -106.31},    // 27
    {0.21, -30.74, -114.15},    // 28
    {0.28, -19.91, -122.03},    // 29
    {0.28, -8.80, -129.66},     // 30
    {-13.41, 3.75, -107.68},    // 31
    {-6.86, 5.40, -113.16},     // 32
    {0.07, 6.78, -114.62},      // 33
    {6.82, 5.16, -113.16},      // 34
    {13.15, 3.67, -107.68},     // 35
    {-45.31, -36.28, -85.00},   // 36
    {-36.77, -42.06, -92.59},   // 37
    {-26.18, -42.69, -94.28},   // 38
    {-17.78, -36.12, -90.92},   // 39
    {-26.49, -32.66, -93.11},   // 40
    {-37.08, -31.90, -91.25},   // 41
    {17.99, -35.91, -90.92},    // 42
    {26.97, -42.62, -94.28},    // 43
    {37.25, -42.65, -92.59},    // 44
    {45.57, -37.07, -85.00},    // 45
    {37.97, -32.33, -91.25},    // 46
    {27.25, -32.85, -93.11},    // 47
    {-24.29, 30.90, -100.84},   // 48
    {-13.89, 25.98, -111.18},   // 49
    {-5.30, 22.27, -116.26},    // 50
    {0.02, 23.76, -117.35},     // 51
    {5.55, 22.12, -116.26},     // 52
    {14.58, 25.87, -111.18},    // 53
    {24.92, 30.52, -100.84},    // 54
    {15.21, 37.02, -107.95},    // 55
    {6.40, 39.39, -112.85},     // 56
    {0.29, 39.78, -114.46},     // 57
    {-5.67, 39.47, -112.85},    // 58
    {-14.27, 36.94, -107.95},   // 59
    {-19.64, 31.26, -100.24},   // 60
    {-5.53, 29.58, -109.83},    // 61
    {0.05, 29.75, -111.78},     // 62
    {5.78, 29.42, -109.83},     // 63
    {20.60, 30.79, -100.24},    // 64
    {5.95, 29.19, -109.37},     // 65
    {0.30, 29.71, -111.49},     // 66
    {-5.36, 29.17, -109.37},    // 67
}};

}  // namespace avp::articulatory
