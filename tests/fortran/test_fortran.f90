! test_fortran.f90 - the bind(C) module works from Fortran: predicates,
! Vinokur, a mesh written from Fortran arrays and read back, error messages.
program test_fortran
  use graft
  implicit none
  type(c_ptr) :: ctx
  type(gr_mesh) :: m, r
  type(gr_vol_params) :: par
  integer(c_int) :: rc
  integer :: npass = 0, nfail = 0
  real(c_double) :: a(3) = [0d0, 0d0, 0d0], b(3) = [1d0, 0d0, 0d0], c(3) = [0d0, 1d0, 0d0]
  real(c_double) :: d(3) = [0d0, 0d0, 1d0], x(11)
  real(c_double), pointer :: xyz(:, :)
  integer(c_int32_t), pointer :: tet(:, :), tri(:, :), zt(:)
  character(len=4096) :: tmpdir
  character(len=4200) :: path

  ! the scratch directory is the first argument (tests/fortran/run.sh gives $BUILD/tmp)
  call get_command_argument(1, tmpdir)
  if (len_trim(tmpdir) == 0) tmpdir = "build/tmp"
  path = trim(tmpdir)//"/fortran_tet.ugrid"

  call check(gr_orient3d(a, b, c, d) < 0d0, "orient3d sign (UGRID-positive tet is negative)")
  call check(gr_orient3d(a, b, c, a) == 0d0, "orient3d degenerate is zero")
  call check(gr_orient2d(a(1:2), b(1:2), c(1:2)) > 0d0, "orient2d counterclockwise")

  rc = gr_ctx_create(ctx)
  call check(rc == GR_OK, "context")
  rc = gr_vinokur(ctx, 1d0, 11, 0.01d0, 0.05d0, x)
  call check(rc == GR_OK .and. abs(x(2) - 0.01d0) < 1d-8 .and. abs(x(11) - 1d0) < 1d-12, &
       "vinokur ends")

  ! one tetrahedron and its four inward boundary triangles, built in Fortran
  call gr_mesh_init(m)
  m%nnode = 4; m%ntet = 1; m%ntri = 4
  m%xyz = gr_alloc(ctx, 12_c_size_t, 8_c_size_t)
  m%tet = gr_alloc(ctx, 4_c_size_t, 4_c_size_t)
  m%tri = gr_alloc(ctx, 12_c_size_t, 4_c_size_t)
  m%tri_zone = gr_alloc(ctx, 4_c_size_t, 4_c_size_t)
  call c_f_pointer(m%xyz, xyz, [3, 4])
  call c_f_pointer(m%tet, tet, [4, 1])
  call c_f_pointer(m%tri, tri, [3, 4])
  call c_f_pointer(m%tri_zone, zt, [4])
  xyz(:, 1) = a; xyz(:, 2) = b; xyz(:, 3) = c; xyz(:, 4) = d
  tet(:, 1) = [0, 1, 2, 3]
  tri(:, 1) = [0, 1, 2]; tri(:, 2) = [0, 3, 1]; tri(:, 3) = [1, 3, 2]; tri(:, 4) = [0, 2, 3]
  zt = 1
  call check(gr_elem_volume(GR_TET, xyz, tet(:, 1)) > 0d0, "tet volume positive")
  rc = gr_mesh_write(ctx, trim(path)//c_null_char, m, c_null_ptr)
  call check(rc == GR_OK, "write ugrid: "//gr_message(ctx))
  rc = gr_mesh_read(ctx, trim(path)//c_null_char, r)
  call check(rc == GR_OK, "read ugrid: "//gr_message(ctx))
  call check(r%nnode == 4 .and. r%ntet == 1 .and. r%ntri == 4, "counts back")
  call gr_mesh_free(ctx, r)
  call gr_mesh_free(ctx, m)

  rc = gr_mesh_read(ctx, trim(tmpdir)//"/no-such-file.ugrid"//c_null_char, r)
  call check(rc == GR_EIO, "missing file is GR_EIO")
  call check(index(gr_message(ctx), "no-such-file") > 0, "message names the file")
  call check(index(gr_strerror(GR_EFORMAT), "GR_EFORMAT") > 0, "strerror")

  ! the parameter record has the C layout: set through C, read in Fortran
  call gr_vol_params_default(par)
  call check(par%growth_ratio == 1.2d0 .and. par%sym_axis == -1, "params defaults")
  rc = gr_vol_params_set(ctx, par, "layers"//c_null_char, "17"//c_null_char, "f"//c_null_char)
  call check(rc == GR_OK .and. par%layers == 17, "params layers")
  rc = gr_vol_params_set(ctx, par, "farfield"//c_null_char, "0,1,2,3,4,5"//c_null_char, &
       "f"//c_null_char)
  call check(rc == GR_OK .and. par%has_box == 1 .and. par%box(6) == 5d0, "params box")
  rc = gr_vol_params_set(ctx, par, "symmetry"//c_null_char, "y=0"//c_null_char, "f"//c_null_char)
  call check(rc == GR_OK .and. par%sym_axis == 1 .and. par%feature_angle == 40d0, "params tail")
  rc = gr_vol_params_set(ctx, par, "colour"//c_null_char, "1"//c_null_char, "f"//c_null_char)
  call check(rc == GR_EINVAL .and. index(gr_message(ctx), "colour") > 0, "params unknown key")
  call octree_checks(ctx)
  call gr_ctx_destroy(ctx)

  print '(a, i0, a, i0, a)', "test_fortran: ", npass, " passed, ", nfail, " failed, 0 skipped"
  if (nfail > 0) stop 1
contains
  ! wall distance and inside/outside of points against the unit cube's
  ! surface (12 outward triangles), from Fortran arrays
  subroutine octree_checks(ctx)
    type(c_ptr), value :: ctx
    real(c_double), target :: cx(3, 8)
    integer(c_int32_t), target :: ct(3, 12)
    real(c_double) :: q(3, 3), cl(3, 3), dd(3), w(3)
    integer(c_int32_t) :: id(3)
    type(c_ptr) :: t
    integer :: k
    do k = 0, 7
       cx(:, k + 1) = [real(iand(k, 1), c_double), real(iand(k / 2, 1), c_double), &
            real(iand(k / 4, 1), c_double)]
    end do
    ct = reshape([0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, &
         2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5], [3, 12])
    rc = gr_octree_build_tris(ctx, cx, ct, 12, t)
    call check(rc == GR_OK, "octree build")
    q(:, 1) = [0.5d0, 0.5d0, 0.25d0]   ! inside, 0.25 from z = 0
    q(:, 2) = [0.5d0, 2.0d0, 0.5d0]    ! outside, 1 from y = 1
    q(:, 3) = [1.5d0, 1.5d0, 0.5d0]    ! outside, sqrt(0.5) from an edge
    rc = gr_octree_nearest_tris(ctx, t, 3, q, 0, id, cl, dd)
    call check(rc == GR_OK .and. abs(dd(1) - 0.25d0) < 1d-15 .and. abs(dd(2) - 1d0) < 1d-15 &
         .and. abs(dd(3) - sqrt(0.5d0)) < 1d-15 .and. abs(cl(3, 1)) < 1d-15 .and. id(1) >= 0, &
         "nearest triangles (wall distance)")
    rc = gr_winding_numbers(ctx, t, 3, q, 1, w)
    call check(rc == GR_OK .and. abs(w(1) - 1d0) < 1d-9 .and. abs(w(2)) < 1d-9, &
         "winding numbers")
    call gr_octree_free(ctx, t)
  end subroutine octree_checks

  subroutine check(ok, what)
    logical, intent(in) :: ok
    character(len=*), intent(in) :: what
    if (ok) then
       npass = npass + 1
    else
       nfail = nfail + 1
       print '(a, a)', "FAIL test_fortran: ", what
    end if
  end subroutine check
end program test_fortran
