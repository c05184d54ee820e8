// Lloyd's k-means (Lloyd 1982) on 4-D features, used by the k-means master
// initialisation (stacking.init = kmeans, paper Sec. 4.3).
//
// From the given initial centres, each iteration assigns every point to its
// nearest centre (squared Euclidean distance, lowest index on ties) and then
// moves each centre to the mean of its points (a centre without points stays
// where it is). It stops after an iteration that changes no label, or after
// `iterations` assignment steps; the centres are then those of the last
// update, the labels those of the last assignment.
#pragma once

#include <opencv2/core/matx.hpp>
#include <vector>

namespace aerostack {

// `centres`: initial centres in, final centres out (k = centres->size() >= 1).
// `labels`: index into centres per point. iterations >= 1.
void KMeans(const std::vector<cv::Vec4d>& points, int iterations, std::vector<cv::Vec4d>* centres,
            std::vector<int>* labels);

}  // namespace aerostack
