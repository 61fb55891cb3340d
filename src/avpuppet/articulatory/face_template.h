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
    {-75.45, -36.15, -35.53},   // 0
    {-72.21, -16.69, -38.22},   // 1
    {-68.15, 2.03, -44.30},     // 2
    {-64.56, 20.66, -50.71},    // 3
    {-58.83, 37.91, -60.24},    // 4
    {-48.07, 51.73, -72.44},    // 5
    {-34.28, 62.42, -86.68},    // 6
    {-18.11, 69.83, -101.68},   // 7
    {0.08, 72.74, -103.29},     // 8
    {18.12, 69.83, -101.68},    // 9
    {34.40, 62.13, -86.68},     // 10
    {48.34, 51.55, -72.44},     // 11
    {59.10, 37.73, -60.24},     // 12
    {65.39, 20.41, -50.71},     // 13
    {68.78, 1.65, -44.30},      // 14
    {72.61, -17.21, -38.22},    // 15
    {75.82, -37.16, -35.53},    // 16
    {-58.87, -49.51, -78.07},   // 17
    {-49.14, -57.52, -88.86},   // 18
    {-36.26, -60.31, -97.24},   // 19
    {-23.09, -59.83, -103.78},  // 20
    {-11.25, -56.02, -106.25},  // 21
    {10.86, -56.38, -106.25},   // 22
    {23.53, -60.61, -103.78},   // 23
    {37.14, -61.34, -97.24},    // 24
    {50.27, -58.26, -88.86},    // 25
    {59.79, -49.98, -78.07},    // 26
    {0.11, -42.31, -106.31},    // 27
    {0.28, -30.75, -114.15},    // 28
    {0.38, -19.94, -122.03},    // 29
    {0.38, -8.81, -129.66},     // 30
    {-13.38, 3.63, -107.68},    // 31
    {-6.79, 5.22, -113.16},     // 32
    {0.14, 6.69, -114.62},      // 33
    {6.88, 5.06, -113.16},      // 34
    {13.17, 3.65, -107.68},     // 35
    {-45.16, -36.33, -85.00},   // 36
    {-36.68, -42.04, -92.59},   // 37
    {-26.19, -42.74, -94.28},   // 38
    {-17.94, -36.30, -90.92},   // 39
    {-26.39, -32.73, -93.11},   // 40
    {-36.88, -31.91, -91.25},   // 41
    {18.06, -36.00, -90.92},    // 42
    {27.01, -42.60, -94.28},    // 43
    {37.21, -42.60, -92.59},    // 44
    {45.57, -37.10, -85.00},    // 45
    {37.94, -32.32, -91.25},    // 46
    {27.29, -32.77, -93.11},    // 47
    {-24.51, 30.94, -100.84},   // 48
    {-14.09, 25.86, -111.18},   // 49
    {-5.37, 22.15, -116.26},    // 50
    {-0.06, 23.59, -117.35},    // 51
    {5.50, 22.01, -116.26},     // 52
    {14.70, 25.75, -111.18},    // 53
    {25.07, 30.50, -100.84},    // 54
    {15.37, 37.05, -107.95},    // 55
    {6.41, 39.41, -112.85},     // 56
    {0.28, 39.77, -114.46},     // 57
    {-5.73, 39.59, -112.85},    // 58
    {-14.52, 37.15, -107.95},   // 59
    {-19.94, 31.23, -100.24},   // 60
    {-5.58, 29.58, -109.83},    // 61
    {-0.04, 29.74, -111.78},    // 62
    {5.75, 29.42, -109.83},     // 63
    {20.79, 30.75, -100.24},    // 64
    {5.92, 29.24, -109.37},     // 65
    {0.21, 29.72, -111.49},     // 66
    {-5.43, 29.21, -109.37},    // 67
}};

}  // namespace avp::articulatory
