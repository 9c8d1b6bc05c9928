/* subgoal/subgoal.h: the umbrella header of libsubgoal. Include this one. */
#ifndef SUBGOAL_SUBGOAL_H
#define SUBGOAL_SUBGOAL_H

#include "subgoal/base.h"
#include "subgoal/model.h"
#include "subgoal/catalogue.h"
#include "subgoal/chain.h"
#include "subgoal/refine.h"
#include "subgoal/executive.h"

#endif
