// Everything pointjet offers, in one include.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/cloud.hpp>
#include <pointjet/errors.hpp>
#include <pointjet/filters.hpp>
#include <pointjet/io.hpp>
#include <pointjet/jet.hpp>
#include <pointjet/jets.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/orient.hpp>
#include <pointjet/outliers.hpp>
#include <pointjet/params.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/progress.hpp>
#include <pointjet/shapes.hpp>
#include <pointjet/tiles.hpp>
#include <pointjet/types.hpp>
