#!/usr/bin/env bash
# Enforces docs/design.md §1's layering: modules/ never imports envs, physics or learners, only physics/
# and envs/ include Bullet or Box2D headers, and no learner imports the CLI library; then the
# include-before-import rule (scripts/check_include_order.py) and that every citation of docs/ resolves
# (scripts/check_doc_refs.py). Also prints a per-module line count.
# No learner imports or links a concrete env: learners see envs only through the env API
# (mimic.envs.api), the registry (names, factories, an env's hooks) and the renderer.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0
bad=$(grep -rnE '^\s*(export\s+)?import\s+mimic\.(envs|physics|learners)\b' modules 2>/dev/null || true)
if [ -n "$bad" ]; then
  echo "layering: modules/ imports a higher layer:"; echo "$bad"; status=1
fi
bad=$(grep -rnE '#\s*include\s*[<"](btBulletDynamicsCommon|Bullet|BulletDynamics|LinearMath|box2d/)' \
  modules learners bench tests/modules 2>/dev/null || true)
if [ -n "$bad" ]; then
  echo "layering: Bullet/Box2D headers outside physics/ and envs/:"; echo "$bad"; status=1
fi
bad=$(grep -rnE '^\s*(export\s+)?import\s+mimic\.learners\b' physics envs 2>/dev/null || true)
if [ -n "$bad" ]; then
  echo "layering: physics/ or envs/ imports learners:"; echo "$bad"; status=1
fi
# The CLI helper library sits above the learners: only learners/cli itself imports it.
bad=$(grep -rnE '^\s*(export\s+)?import\s+mimic\.learners\.cli\b' learners --include='*.cpp' --include='*.cppm' \
  2>/dev/null | grep -v '^learners/cli/' || true)
if [ -n "$bad" ]; then
  echo "layering: a learner imports the CLI library mimic.learners.cli:"; echo "$bad"; status=1
fi
# Every envs/* module other than api, registry and render is a concrete env.
kEnvFacades='api|registry|render'
bad=$( (grep -rnE '^\s*(export\s+)?import\s+mimic\.envs\.[a-z0-9_]+' learners --include='*.cpp' --include='*.cppm' \
          --include='*.h' 2>/dev/null || true;
        grep -rnE '^[^#]*mimic[._]envs[._][a-z0-9_]+' learners --include=CMakeLists.txt 2>/dev/null || true) |
  while IFS= read -r hit; do
    for m in $(grep -oE 'mimic[._]envs[._][a-z0-9_]+' <<<"${hit#*:*:}"); do
      [[ "$m" =~ ^mimic[._]envs[._]($kEnvFacades)$ ]] || echo "$hit"
    done
  done | sort -u)
if [ -n "$bad" ]; then
  echo "layering: a learner imports or links a concrete env (reach it through mimic.envs.registry and its hooks):"
  echo "$bad"; status=1
fi
[ $status -eq 0 ] && echo "layering: ok"
python3 scripts/check_include_order.py || status=1
python3 scripts/check_doc_refs.py || status=1
echo "lines per module (interface + implementation):"
for dir in modules/* physics/* envs/* learners/*; do
  [ -d "$dir" ] || continue
  n=$(find "$dir" -name '*.cppm' -o -name '*.cpp' -o -name '*.h' | xargs -r cat | wc -l)
  printf '  %-28s %6d\n' "$dir" "$n"
done
exit $status
